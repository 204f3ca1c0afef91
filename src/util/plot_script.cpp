// Runs scripts/plot.py; see plot_script.h for why the plots live in a script.
#include "util/plot_script.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <system_error>

#include "util/atomic_file.h"
#include "util/error.h"

extern char** environ;

namespace fs = std::filesystem;

namespace voltex {
namespace {

const char* python() { return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3"; }

// plot.py's own errors are one line, and Python's (a traceback) end on the exception: the
// last line is the cause either way.
std::string last_line(const std::string& text) {
    std::size_t end = text.find_last_not_of(" \t\r\n");
    if (end == std::string::npos) return "";
    std::size_t begin = text.rfind('\n', end);
    begin = begin == std::string::npos ? 0 : begin + 1;
    return text.substr(begin, end + 1 - begin);
}

struct ScriptRun {
    int status = 0;  // as from waitpid
    std::string output;
};

// Runs argv (argv[0] looked up on PATH) with stdout and stderr into one pipe that is read to
// its end, so a chatty script cannot block on a full pipe. Throws "PNG: ..." if it cannot start.
ScriptRun run_and_capture(const std::vector<std::string>& argv, const std::string& png) {
    std::array<int, 2> fds{};
    if (pipe2(fds.data(), O_CLOEXEC) != 0)
        throw file_error(png, std::string("cannot run the plot script: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    if (err != 0) {
        close(fds[0]);
        throw file_error(png, "cannot run " + argv[0] + " (" + std::strerror(err) +
                                  "): install python3 and python3-matplotlib");
    }
    ScriptRun r;
    std::array<char, 4096> buf;
    for (;;) {
        ssize_t n = read(fds[0], buf.data(), buf.size());
        if (n > 0) r.output.append(buf.data(), std::size_t(n));
        else if (n == 0 || errno != EINTR) break;
    }
    close(fds[0]);
    while (waitpid(pid, &r.status, 0) < 0 && errno == EINTR) {
    }
    return r;
}

}  // namespace

std::string scripts_dir() {
    if (const char* env = std::getenv("VOLTEX_SCRIPTS"); env && *env) return env;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const char* rel : {"../scripts", "../../scripts"}) {
            fs::path p = exe.parent_path() / rel;
            if (fs::is_regular_file(p / "plot.py", ec)) return fs::weakly_canonical(p, ec).string();
        }
    }
    return std::string(VOLTEX_SOURCE_DIR) + "/scripts";
}

void run_plot_script(const std::string& kind, const std::string& csv, const std::string& png,
                     const std::vector<std::string>& extra_args) {
    const std::string script = (fs::path(scripts_dir()) / "plot.py").string();
    std::error_code ec;
    if (!fs::is_regular_file(script, ec))
        throw file_error(png, script + " not found (set VOLTEX_SCRIPTS to voltex's scripts folder)");
    std::vector<std::string> argv = {python(), script, kind, csv, png};
    argv.insert(argv.end(), extra_args.begin(), extra_args.end());
    ScriptRun r = run_and_capture(argv, png);
    if (WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0) return;
    std::string cause = last_line(r.output);
    if (cause.empty())
        cause = WIFSIGNALED(r.status) ? "plot.py killed by signal " + std::to_string(WTERMSIG(r.status))
                                      : "plot.py exited with status " + std::to_string(WEXITSTATUS(r.status));
    throw file_error(png, cause);
}

PlotCsv::PlotCsv(const std::optional<std::string>& csv_path, const std::string& png, const std::string& text) {
    if (csv_path) {
        path_ = *csv_path;
        return;
    }
    std::random_device rd;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".csv.tmp-%08x%08x", rd(), rd());
    path_ = png + suffix;
    write_file_atomically(path_, [&](std::ostream& o) { o << text; });
    temporary_ = true;
}

PlotCsv::~PlotCsv() {
    std::error_code ignored;
    if (temporary_) fs::remove(path_, ignored);
}

}  // namespace voltex

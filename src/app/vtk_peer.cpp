#include "app/vtk_peer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "util/error.h"
#include "util/plot_script.h"

extern char** environ;

namespace voltex {

nlohmann::json vtk_camera(const Camera& c, double fov_deg) {
    auto v = [](glm::dvec3 p) { return nlohmann::json::array({p.x, p.y, p.z}); };
    // Half the view height at unit distance along the view direction is tan(fov / 2); for
    // an orthographic camera, half the height of the view volume (proj[1][1] = 1 / half).
    nlohmann::json j = {{"position", v(c.eye)},
                        {"focal_point", v(c.eye + c.forward)},
                        {"view_up", v(c.up)},
                        {"view_angle", fov_deg},
                        {"parallel", c.orthographic},
                        {"clipping_range", {c.near_plane, c.far_plane}}};
    if (c.orthographic) j["parallel_scale"] = 1.0 / std::abs(c.proj[1][1]);
    return j;
}

namespace {

// The last line the script wrote to its log: the cause, when it stopped.
std::string log_tail(const std::string& path) {
    std::ifstream in(path);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last.empty() ? "" : " (its log: " + last + ")";
}

}  // namespace

VtkPeer::VtkPeer(const nlohmann::json& job, const std::string& log_path) : log_(log_path) {
    const std::string script = (std::filesystem::path(scripts_dir()) / "vtk_peer.py").string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(script, ec))
        throw Error("--peers: " + script + " not found (set VOLTEX_SCRIPTS to voltex's scripts folder)");
    // A script that dies must not kill voltex with SIGPIPE on the next write: the write fails
    // and says so instead.
    signal(SIGPIPE, SIG_IGN);
    std::array<int, 2> in{}, out{};
    if (pipe2(in.data(), O_CLOEXEC) != 0 || pipe2(out.data(), O_CLOEXEC) != 0)
        throw Error(std::string("--peers: cannot make pipes: ") + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_addopen(&actions, 2, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv = {"xvfb-run", "-a", "-s", "-screen 0 1024x1024x24", "/usr/bin/python3", script};
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int err = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(in[0]);
    close(out[1]);
    to_ = in[1], from_ = out[0];
    if (err != 0) {
        pid_ = -1;
        throw Error(std::string("--peers: cannot run xvfb-run (") + std::strerror(err) +
                    "): install xvfb and python3-vtk9");
    }
    hello_ = request(job);
}

VtkPeer::~VtkPeer() {
    if (to_ >= 0) {
        const char quit[] = "{\"quit\": true}\n";
        (void)!write(to_, quit, sizeof quit - 1);
        close(to_);
    }
    if (from_ >= 0) close(from_);
    if (pid_ > 0) {
        int status = 0;
        while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
    }
}

nlohmann::json VtkPeer::request(const nlohmann::json& j) {
    const std::string line = j.dump() + "\n";
    for (std::size_t done = 0; done < line.size();) {
        const ssize_t n = write(to_, line.data() + done, line.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error("--peers: VTK's script stopped" + log_tail(log_));
        done += std::size_t(n);
    }
    std::size_t end;
    while ((end = pending_.find('\n')) == std::string::npos) {
        std::array<char, 4096> buf;
        const ssize_t n = read(from_, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw Error("--peers: VTK's script ended without an answer (is python3-vtk9 installed?)" + log_tail(log_));
        pending_.append(buf.data(), std::size_t(n));
    }
    const std::string answer = pending_.substr(0, end);
    pending_.erase(0, end + 1);
    nlohmann::json r = nlohmann::json::parse(answer, nullptr, false);
    if (r.is_discarded() || !r.is_object()) throw Error("--peers: VTK's script answered '" + answer + "'");
    if (!r.value("ok", false)) throw Error("--peers: VTK: " + r.value("error", std::string("failed")));
    return r;
}

double VtkPeer::frame(const std::string& renderer, const Camera& cam, double fov_deg, const std::string& png) {
    nlohmann::json j = {{"renderer", renderer}, {"camera", vtk_camera(cam, fov_deg)}};
    if (!png.empty()) j["png"] = png;
    return request(j).at("ms").get<double>();
}

}  // namespace voltex

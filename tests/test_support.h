// Shared helpers for voltex tests: where the data is, a Vulkan context with validation on
// that fails the test on any validation message, and image helpers.
#pragma once
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <system_error>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "gpu/vulkan_context.h"
#include "util/error.h"
#include "volume/read_volume.h"

// VOLTEX_ASAN: this build runs under AddressSanitizer (CI's sanitizer build). GCC says so
// with __SANITIZE_ADDRESS__, clang with __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define VOLTEX_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VOLTEX_ASAN 1
#endif
#endif

namespace voltex::test {

inline std::string source_dir() { return VOLTEX_SOURCE_DIR; }
inline std::string shared_data(const std::string& name) {
    return source_dir() + "/../shared/data/" + name;
}
inline std::string mri_brain() { return "/usr/share/mricron/templates/ch2better.nii.gz"; }
// The whole UNC CThead from ../shared/data (256x256x113, big-endian int16 0..3272, 1x1x2 mm),
// read once per test process.
inline const Volume& shared_cthead() {
    static const Volume v = [] {
        RawOptions o;
        o.dims = {256, 256, 113};
        o.type = VoxelType::I16;
        o.big_endian = true;
        o.spacing = {1, 1, 2};
        return read_volume(shared_data("CThead_256x256x113_int16be.raw.gz"), &o);
    }();
    return v;
}
// build/test-output/<Suite.Test>: a folder per test, because ctest runs tests as parallel
// processes and two tests writing one file name (a TF, a scene) raced each other.
inline std::string output_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "shared";
    for (char& c : test)
        if (c == '/') c = '_';  // parameterised tests are named Suite/Name.Case/0
    std::string dir = std::string(VOLTEX_TEST_OUTPUT_DIR) + "/" + test;
    std::filesystem::create_directories(dir);
    return dir;
}

// Under CI (the CI variable set and not "0" or "false"), where the data, python3 and xvfb
// are there by contract.
inline bool under_ci() {
    const char* c = std::getenv("CI");
    return c && *c && std::string(c) != "0" && std::string(c) != "false";
}

// A test that needs something the machine may lack (real data, python3, a display): skipped
// where it is missing, except under CI, where a missing prerequisite fails the test instead
// of hiding it as a skip.
#define VOLTEX_REQUIRE(condition, what)                                                     \
    do {                                                                                    \
        if (!(condition)) {                                                                 \
            if (::voltex::test::under_ci()) FAIL() << "missing under CI: " << what;         \
            GTEST_SKIP() << "missing: " << what;                                            \
        }                                                                                   \
    } while (0)

// A context with the validation layer on (VOLTEX_VALIDATION is set by ctest too).
inline std::unique_ptr<VulkanContext> make_context() {
    ContextOptions o;
    o.validation = true;
    return std::make_unique<VulkanContext>(o);
}

// Fails the current test if the layer reported anything.
inline void expect_no_validation_messages(const VulkanContext& ctx) {
    auto msgs = ctx.validation_messages();
    EXPECT_TRUE(msgs.empty()) << msgs.size() << " validation message(s), first: "
                              << (msgs.empty() ? "" : msgs.front());
}

// A fresh folder under the system temp directory, removed with everything in it at scope end.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::random_device rd;
        path = std::filesystem::temp_directory_path() /
               ("voltex-test-" + std::to_string(rd()) + std::to_string(rd()));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string file(const std::string& name) const { return (path / name).string(); }
    std::string str() const { return path.string(); }
};

// A shell command's exit status (-1 if it did not exit normally) and its stdout and stderr
// together.
struct CommandRun {
    int status;
    std::string out;
};

inline CommandRun run_command(const std::string& command) {
    FILE* p = popen((command + " 2>&1").c_str(), "r");
    if (!p) return {-1, ""};
    std::string out;
    std::array<char, 4096> buf;
    while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    int st = pclose(p);
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

// A JUnit report as a CI system's parser reads it (Python's xml.etree): a line of counts,
// "tests=N failures=N errors=N cases=N", then "failure: NAME | MESSAGE" (or "error: ...")
// for each case that did not pass. Status non-zero if the XML does not parse.
inline constexpr const char* kPython = "/usr/bin/python3";
inline bool have_python() { return std::filesystem::exists(kPython); }
inline CommandRun read_junit_with_python(const std::string& path) {
    // Inside single quotes for the shell, so the program has none.
    const char* program = R"(import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites", root.tag
suites = root.findall("testsuite")
assert len(suites) == 1, len(suites)
s = suites[0]
cases = s.findall("testcase")
print("tests=%s failures=%s errors=%s cases=%d" % (s.get("tests"), s.get("failures"), s.get("errors"), len(cases)))
for c in cases:
    for kind in ("failure", "error"):
        e = c.find(kind)
        if e is not None:
            print("%s: %s | %s" % (kind, c.get("name"), e.get("message")))
)";
    return run_command(std::string(kPython) + " -c '" + program + "' '" + path + "'");
}

// `f` throws a voltex Error (not another exception) whose message is one line and contains
// every one of `parts`.
inline void expect_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
    try {
        f();
        ADD_FAILURE() << "no voltex::Error thrown; expected one mentioning '" << parts.front() << "'";
    } catch (const Error& e) {
        const std::string msg = e.what();
        for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected voltex::Error, got another exception: " << e.what();
    }
}

#define VOLTEX_REQUIRE_FILE(path)                                            \
    do {                                                                     \
        if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << (path); \
    } while (0)

}  // namespace voltex::test

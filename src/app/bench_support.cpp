#include "app/bench_support.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "app/cli_args.h"
#include "util/error.h"

namespace voltex {

std::string machine_description() {
    std::string cpu = "unknown CPU";
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) {
            cpu = line.substr(line.find(':') + 2);
            break;
        }
    return "CPU: " + cpu + ", " + std::to_string(std::thread::hardware_concurrency()) +
           " hardware threads; compiler: " +
#if defined(__clang__)
           "clang "
#else
           "g++ "
#endif
           + __VERSION__ + "; flags: " + VOLTEX_BUILD_FLAGS;
}

std::vector<unsigned> parse_threads(const std::string& s) {
    std::vector<unsigned> out;
    for (auto& t : split_list(s)) {
        char* end = nullptr;
        long n = std::strtol(t.c_str(), &end, 10);
        if (!end || *end || n < 1 || n > 1024) throw Error("--threads: '" + t + "' is not a thread count");
        out.push_back(unsigned(n));
    }
    if (out.empty()) throw Error("--threads: give at least one thread count");
    return out;
}

std::string shown_path(const std::string& path) {
    const std::filesystem::path p = std::filesystem::path(path).lexically_normal();
    const std::string rel = p.lexically_relative(std::filesystem::path(VOLTEX_SOURCE_DIR).lexically_normal()).string();
    return rel.empty() || rel.rfind("../../", 0) == 0 ? path : rel;
}

std::string with_suffix(const std::string& path, const std::string& suffix) {
    auto dot = path.rfind('.');
    if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return path + "-" + suffix;
    return path.substr(0, dot) + "-" + suffix + path.substr(dot);
}

CameraParams orbit_frame(CameraParams camera, uint32_t frame, uint32_t frames) {
    camera.azimuth_deg += 360.0 * (frame == 0 ? 0 : frame - 1) / frames;
    return camera;
}

}  // namespace voltex

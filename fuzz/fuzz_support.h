// Shared by the fuzz targets: a scratch file for the parsers that read a path, and the one
// rule every target checks besides the sanitizers: a parser rejects bad input only with
// voltex::Error. Any other exception escapes, terminates the process, and libFuzzer reports it
// as a crash like a sanitizer finding.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "util/error.h"

namespace voltex::fuzz {

// A private folder for this process (in /dev/shm when there is one: no disk writes per input).
inline const std::string& scratch_dir() {
    static const std::string dir = [] {
        std::string base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
        std::string pattern = base + "/voltex-fuzz-XXXXXX";
        if (!mkdtemp(pattern.data())) std::abort();
        return pattern;
    }();
    return dir;
}

// Writes the input to scratch_dir()/name and returns that path.
inline std::string scratch_file(const std::string& name, const uint8_t* data, std::size_t size) {
    const std::string path = scratch_dir() + "/" + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!out) std::abort();
    return path;
}

template <typename F>
void only_voltex_errors(F&& parse) {
    try {
        parse();
    } catch (const voltex::Error&) {
        // The expected way to refuse an input.
    }
}

}  // namespace voltex::fuzz

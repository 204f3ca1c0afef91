// Temp file + rename; see atomic_file.h for why.
#include "util/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include "util/error.h"

namespace voltex {
namespace {

// Creates an empty, new temp file beside `path` and returns its name. fopen's "x" refuses an
// existing file, so two writers of the same target never share a temp file.
std::string create_temp_beside(const std::string& path) {
    std::random_device rd;
    int last_errno = 0;
    for (int attempt = 0; attempt < 8; ++attempt) {
        const uint64_t r = uint64_t(rd()) << 32 ^ rd();
        char suffix[32];
        std::snprintf(suffix, sizeof(suffix), ".tmp-%016llx",
                      static_cast<unsigned long long>(r));
        const std::string temp = path + suffix;
        if (std::FILE* f = std::fopen(temp.c_str(), "wbx")) {
            std::fclose(f);
            return temp;
        }
        last_errno = errno;
        if (last_errno != EEXIST) break;
    }
    throw file_error(path, "cannot create a temporary file beside it: " +
                               std::generic_category().message(last_errno));
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& writer) {
    const std::string temp = create_temp_beside(path);
    std::error_code ignored;
    try {
        {
            std::ofstream out(temp, std::ios::binary | std::ios::trunc);
            if (!out) throw file_error(path, "cannot open temporary file " + temp);
            errno = 0;
            writer(out);
            out.flush();
            out.close();
            // The stream keeps no reason; errno still holds the failed write's (ENOSPC on
            // a full disk, EFBIG past a file-size limit).
            if (out.fail())
                throw file_error(path, std::string("write failed: ") +
                                           (errno ? std::generic_category().message(errno) : "disk full or no permission?"));
        }
        std::error_code ec;
        std::filesystem::rename(temp, path, ec);
        if (ec) throw file_error(path, "cannot replace file: " + ec.message());
    } catch (const Error&) {
        std::filesystem::remove(temp, ignored);
        throw;
    } catch (const std::exception& e) {
        std::filesystem::remove(temp, ignored);
        throw file_error(path, std::string("write failed: ") + e.what());
    } catch (...) {
        std::filesystem::remove(temp, ignored);
        throw;
    }
}

void write_file_atomically(const std::string& path, std::span<const uint8_t> bytes) {
    write_file_atomically(path, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
    });
}

void create_parent_folders(const std::string& path) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (dir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw file_error(path, "cannot create folder " + dir.string() + ": " + ec.message());
}

}  // namespace voltex

#include "util/assets.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "util/error.h"

namespace fs = std::filesystem;

namespace voltex {

std::string assets_dir() {
    if (const char* env = std::getenv("VOLTEX_ASSETS"); env && *env) return env;
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const char* rel : {"../assets", "../../assets", "../share/voltex/assets"}) {
            fs::path p = exe.parent_path() / rel;
            if (fs::is_directory(p / "tf", ec)) return fs::weakly_canonical(p, ec).string();
        }
    }
    return std::string(VOLTEX_SOURCE_DIR) + "/assets";
}

std::string asset_path(const std::string& relative) {
    fs::path p = fs::path(assets_dir()) / relative;
    std::error_code ec;
    if (!fs::exists(p, ec))
        throw file_error(p.string(), "asset not found (set VOLTEX_ASSETS to the assets folder)");
    return p.string();
}

}  // namespace voltex

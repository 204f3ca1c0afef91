#include "volume/folder_files.h"

#include <filesystem>

#include "util/error.h"

namespace voltex {

std::vector<std::string> regular_files(const std::string& folder) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code type_ec;  // a file that vanished or cannot be inspected is not listed
        if (it->is_regular_file(type_ec)) files.push_back(it->path().string());
    }
    if (ec) throw file_error(folder, "cannot list the folder: " + ec.message());
    return files;
}

}  // namespace voltex

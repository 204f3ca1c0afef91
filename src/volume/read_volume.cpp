// Dispatch by extension. The extension, not the content, decides: raw data has no signature to
// sniff, and a name that disagrees with the content is better reported than guessed around.
#include "volume/read_volume.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "util/error.h"
#include "volume/nifti_reader.h"
#include "volume/nrrd_reader.h"

namespace voltex {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Volume read_volume(const std::string& path, const RawOptions* raw) {
    std::string name = std::filesystem::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });

    if (ends_with(name, ".nii") || ends_with(name, ".nii.gz")) return read_nifti(path);
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return read_nrrd(path);
    if (ends_with(name, ".raw") || ends_with(name, ".raw.gz")) {
        if (!raw) throw file_error(path, "raw volumes need --raw-dims and --raw-type");
        return read_raw(path, *raw);
    }
    throw file_error(path, "unknown volume format; voltex reads .nii, .nii.gz, .nrrd, .nhdr, "
                           ".raw and .raw.gz");
}

}  // namespace voltex

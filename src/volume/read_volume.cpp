// Dispatch by extension, and by content where the extension cannot tell. Raw data has no
// signature to sniff, so the known extensions decide first and a name that disagrees with
// the content is reported rather than guessed around; DICOM files often have no extension at
// all, and folders have none, so those are recognised by their first bytes.
#include "volume/read_volume.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>

#include "util/error.h"
#include "volume/dicom_reader.h"
#include "volume/dicom_structure.h"
#include "volume/file_bytes.h"
#include "volume/nifti_reader.h"
#include "volume/nrrd_reader.h"
#include "volume/tiff_stack_reader.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class Kind { Unknown, Dicom, Tiff };

Kind sniff(const std::string& path) {
    const BytesPrefix head = read_file_prefix(path, 132, Gunzip::Never);
    if (has_dicom_magic(head.bytes)) return Kind::Dicom;
    if (has_tiff_magic(head.bytes)) return Kind::Tiff;
    return Kind::Unknown;
}

Kind folder_kind(const std::string& folder) {
    bool dicom = false, tiff = false;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code type_ec;
        if (!it->is_regular_file(type_ec)) continue;
        const Kind k = sniff(it->path().string());
        dicom = dicom || k == Kind::Dicom;
        tiff = tiff || k == Kind::Tiff;
    }
    if (ec) throw file_error(folder, "cannot list the folder: " + ec.message());
    if (dicom && tiff) {
        throw file_error(folder, "holds both DICOM and TIFF files; give a folder of one kind");
    }
    if (!dicom && !tiff) {
        throw file_error(folder, "no DICOM (Part 10) or TIFF files in this folder");
    }
    return dicom ? Kind::Dicom : Kind::Tiff;
}

std::array<double, 3> stack_spacing(const ReadOptions& o) {
    return o.raw ? o.raw->spacing : std::array<double, 3>{1, 1, 1};
}

void print_warning(const std::string& message) {
    std::cerr << "voltex: warning: " << message << "\n";
}

}  // namespace

Volume read_volume(const std::string& path, const ReadOptions& options) {
    const WarningSink warn = options.warn ? options.warn : WarningSink(print_warning);
    std::string name = fs::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });

    std::error_code ec;
    Kind kind = Kind::Unknown;
    if (fs::is_directory(path, ec)) {
        kind = folder_kind(path);
    } else if (ends_with(name, ".dcm") || ends_with(name, ".dicom") || ends_with(name, ".ima")) {
        kind = Kind::Dicom;
    } else if (ends_with(name, ".tif") || ends_with(name, ".tiff")) {
        kind = Kind::Tiff;
    }
    if (kind == Kind::Dicom) return read_dicom_series(path, options.series, warn);
    if (!options.series.empty()) {
        throw file_error(path, "--series " + options.series + " applies to DICOM series only");
    }
    if (kind == Kind::Tiff) return read_tiff_stack(path, stack_spacing(options));

    if (ends_with(name, ".nii") || ends_with(name, ".nii.gz")) return read_nifti(path);
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return read_nrrd(path);
    if (ends_with(name, ".raw") || ends_with(name, ".raw.gz")) {
        const bool described = options.raw && options.raw->dims != std::array<int64_t, 3>{0, 0, 0};
        if (!described) throw file_error(path, "raw volumes need --raw-dims and --raw-type");
        return read_raw(path, *options.raw);
    }
    if (fs::is_regular_file(path, ec)) {
        switch (sniff(path)) {
            case Kind::Dicom: return read_dicom_series(path, options.series, warn);
            case Kind::Tiff: return read_tiff_stack(path, stack_spacing(options));
            case Kind::Unknown: break;
        }
        // Any other file described by --raw-dims is raw samples after --raw-offset bytes of
        // header (VolPack's .den, InVesalius's matrix.dat, a .vol, a .bin).
        if (options.raw && options.raw->dims != std::array<int64_t, 3>{0, 0, 0}) return read_raw(path, *options.raw);
    }
    throw file_error(path, "unknown volume format; voltex reads .nii, .nii.gz, .nrrd, .nhdr, "
                           ".raw, .raw.gz (or any file with --raw-dims), DICOM series and TIFF stacks (a folder, or a file "
                           "of one)");
}

Volume read_volume(const std::string& path, const RawOptions* raw) {
    ReadOptions options;
    if (raw) options.raw = *raw;
    return read_volume(path, options);
}

}  // namespace voltex

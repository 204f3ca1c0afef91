// One entry point for every volume file or folder: picks the reader from the name or content.
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "volume/raw_reader.h"
#include "volume/volume.h"

namespace voltex {

struct ReadOptions {
    // .raw / .raw.gz: what the bytes are (required). TIFF stacks: only `spacing` is used, and
    // dims and type may stay 0 (what --raw-spacing alone gives).
    std::optional<RawOptions> raw;
    // DICOM folders with several series: a SeriesInstanceUID or a 1-based index. Empty: the
    // only series, or the series of the file given. Any other format: must be empty.
    std::string series;
    // Problems voltex corrected and wants the user to know about (one line "PATH: what").
    // Empty: printed to stderr as "voltex: warning: ...".
    std::function<void(const std::string&)> warn;
};

// Files: .nii, .nii.gz -> NIfTI-1; .nrrd, .nhdr -> NRRD; .raw, .raw.gz -> raw; .dcm, .dicom,
// .ima, or any name whose content starts like DICOM Part 10 -> the DICOM series the file
// belongs to; .tif, .tiff, or TIFF content -> the file's pages as slices. Folders: a DICOM
// series if it holds DICOM files, a TIFF stack if it holds TIFF files (both: an error). Case
// does not matter. Throws voltex::Error "PATH: problem" for unknown formats, missing raw
// options and anything the readers reject (including f32 volumes with NaN or Inf voxels).
Volume read_volume(const std::string& path, const ReadOptions& options);

// The same with only raw options (null: none).
Volume read_volume(const std::string& path, const RawOptions* raw);

}  // namespace voltex

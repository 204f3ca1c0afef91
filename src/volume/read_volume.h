// One entry point for every volume file: picks the reader from the file name.
#pragma once
#include <string>

#include "volume/raw_reader.h"
#include "volume/volume.h"

namespace voltex {

// .nii, .nii.gz -> NIfTI-1; .nrrd, .nhdr -> NRRD; .raw, .raw.gz -> raw with `raw` describing
// the bytes (required for raw, ignored otherwise). Case does not matter. Throws voltex::Error
// "PATH: problem" for unknown extensions, missing raw options and anything the readers reject
// (including f32 volumes with NaN or Inf voxels).
Volume read_volume(const std::string& path, const RawOptions* raw);

}  // namespace voltex

// NIfTI-1 single-file volumes (.nii, .nii.gz), read with voltex's own header parser.
//
// Supported datatypes: 2 (uint8), 4 (int16), 512 (uint16), 16 (float32), and 256 (int8) and
// 8 (int32), which come back as F32 since voltex has no such voxel types (int32 values past
// 2^24 lose precision in float). Either byte order (told apart by sizeof_hdr == 348).
// dim[0] may be 3 to 7 as long as every dimension past the third is 1.
// scl_slope/scl_inter are applied when the slope is non-zero and not (1, 0); the volume's type
// is then F32, since its values are no longer the stored integers.
//
// Placement: spacing is |pixdim[1..3]|. The origin is the translation only: qoffset when
// qform_code > 0, else the sform's last column when sform_code > 0, else 0; rotation and axis
// flips are ignored for now (voxel axes are taken as world +x, +y, +z). NIfTI's offset is the
// centre of voxel (0,0,0); Volume::origin is its corner, so half a voxel is subtracted.
#pragma once
#include <string>

#include "volume/volume.h"

namespace voltex {

Volume read_nifti(const std::string& path);

}  // namespace voltex

// NRRD volumes (https://teem.sourceforge.net/nrrd/format.html), versions NRRD0001-NRRD0005.
//
// Supported: attached headers (.nrrd) and detached ones (.nhdr with "data file:" naming one
// file relative to the header), encodings raw and gzip, either byte order, the types uchar,
// short, ushort and float in all their NRRD spellings, dimension 3, "spacings" or
// "space directions" (spacing = vector lengths; rotation is ignored), "space origin",
// "byte skip" (including -1 for raw data at the end of the file).
// Not supported, each with an error naming the field: other types, other encodings,
// "line skip" > 0, multi-file data ("data file: LIST" and the "%d" form).
#pragma once
#include <string>

#include "volume/volume.h"

namespace voltex {

// `origin` of the result is the corner of voxel (0,0,0): NRRD's "space origin" (the centre
// of the first sample) minus half a voxel.
Volume read_nrrd(const std::string& path);

}  // namespace voltex

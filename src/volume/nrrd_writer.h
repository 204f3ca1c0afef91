// Writing a Volume as NRRD with an attached header, readable by voltex, 3D Slicer, ITK and teem.
#pragma once
#include <string>

#include "volume/volume.h"

namespace voltex {

// Writes `v` in its own voxel type (u8 -> uchar, i16 -> short, u16 -> ushort, f32 -> float),
// little endian, raw or gzip-encoded. Placement goes in "space directions" (a diagonal of the
// spacings; NRRD forbids "spacings" beside "space origin") and "space origin" (the centre of
// voxel (0,0,0), i.e. v.origin + half a voxel). Values of integer volumes are rounded and
// clamped to the type's range. The file is written atomically (see util/atomic_file.h).
void write_nrrd(const Volume& v, const std::string& path, bool gzip);

}  // namespace voltex

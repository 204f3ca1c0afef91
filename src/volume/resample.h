// Geometry and type changes of a Volume: cropping, 2x downsampling, trilinear resampling and
// conversion between voxel types. All keep the volume where it was in world space (origin is
// the corner of voxel (0,0,0)) and keep `source`.
//
// All work on the stored samples and keep the type and the rescale. One invariant throughout: a
// volume whose type is an integer type holds only values that type can store, so results of
// averaging or interpolation are rounded (half away from zero) and clamped for the integer
// types; f32 volumes keep the exact float results.
#pragma once
#include <array>
#include <cstdint>

#include "util/worker_pool.h"
#include "volume/volume.h"

namespace voltex {

// The box [begin, begin + size) of `v`; origin moves by begin * spacing. Throws voltex::Error
// if the box is empty or reaches past v.dims.
Volume crop(const Volume& v, std::array<uint32_t, 3> begin, std::array<uint32_t, 3> size);

// Halves every axis longer than 1 (odd sizes round up) by averaging 2x2x2 boxes; the last box
// of an odd axis averages the one or more voxels it has. Spacing doubles along halved axes, so
// an odd axis grows by half an output voxel of extent at the far end. Axes of size 1 are kept.
Volume downsample2(const Volume& v);

// Resamples to `new_dims` over the same physical extent (spacing = old spacing * old dims /
// new dims), sampling the input trilinearly at each new voxel's centre and clamping to the
// edge voxels outside the input's centres. Equal dims give an exact copy. With a pool, rows
// are shared among its threads (the same values whatever the thread count).
Volume resample_trilinear(const Volume& v, std::array<uint32_t, 3> new_dims, WorkerPool* pool = nullptr);

// The values (rescale applied) clamped to `type`'s range and rounded (integer types) or copied
// (f32); the result has no rescale.
Volume convert_type(const Volume& v, VoxelType type);

}  // namespace voltex

// Textures made slab by slab: a region of a volume's samples is quantised (r8, r16, bc4),
// turned into gradient texels (bc3-gradient) or classified (rgba8, bc3) a slab of z slices at
// a time, and each slab encoded straight into its place in the texture. Every encoding here stores 4x4x1
// blocks (or texels), so a slab's bytes are one contiguous run of the whole texture's and the
// result is byte for byte the texture of the whole region made at once; but no whole-region
// copy exists on the host (16 bits a voxel for the quantised scalars, 32 for gradient or
// classified texels, several times the volume's own u8 samples), only one slab of about
// kSlabVoxels.
#pragma once
#include <cstddef>
#include <optional>
#include <string>

#include "classify/scalar_fields.h"
#include "classify/scalar_window.h"
#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "util/worker_pool.h"
#include "volume/volume.h"

namespace voltex {

// Voxels a slab holds at most (whole slices, at least one): 4 Mi voxels is 8 MiB of 16-bit
// texels or 16 MiB of gradient texels, and at 2 threads hundreds of chunks a slab.
constexpr std::size_t kSlabVoxels = std::size_t(1) << 22;

class TextureSink;

// With a `sink` (codec/texture_sink.h), each function below gives the slabs to it instead of
// holding them: the texture it returns has no bytes, and the sink's texture (named `purpose`)
// is left begun, for the caller to end (keep) or drop; on a cancel it is dropped.

// r8, r16 or bc4 of region `r` of `v` over window `w`. std::nullopt if `cancel` fired.
std::optional<EncodedTexture> encode_scalar_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                   Encoding e, Bc3Quality q, WorkerPool& pool,
                                                   const CancelToken* cancel = nullptr,
                                                   const ProgressFn& progress = {}, TextureSink* sink = nullptr,
                                                   const std::string& purpose = {},
                                                   std::size_t slab_voxels = kSlabVoxels);

// bc3-gradient of region `r`: gradients (scale `gradient_scale`, unit the width of `range`)
// in RGB, the scalar over `w` in A.
std::optional<EncodedTexture> encode_gradient_region(const Volume& v, const Region& r, const ScalarWindow& w,
                                                     ValueRange range, double gradient_scale, Bc3Quality q,
                                                     WorkerPool& pool, const CancelToken* cancel = nullptr,
                                                     const ProgressFn& progress = {}, TextureSink* sink = nullptr,
                                                     const std::string& purpose = {},
                                                     std::size_t slab_voxels = kSlabVoxels);

// rgba8 (premultiplied) or bc3 (straight colour) of region `r`, classified by `tf` (`range`:
// the whole volume's value range) a slab at a time: the bytes of classifying the whole volume
// and cutting `r` out of it. `shown` (if given) is set to whether any texel has opacity.
std::optional<EncodedTexture> encode_classified_region(const Volume& v, const Region& r, const TransferFunction& tf,
                                                       ValueRange range, Encoding e, Bc3Quality q, WorkerPool& pool,
                                                       bool* shown = nullptr, const CancelToken* cancel = nullptr,
                                                       const ProgressFn& progress = {}, TextureSink* sink = nullptr,
                                                       const std::string& purpose = {},
                                                       std::size_t slab_voxels = kSlabVoxels);

}  // namespace voltex

// Classification: scalar volume -> RGBA8 through a transfer function, in the worker pool.
//
// Premultiplied (opacity-weighted) colour is what makes trilinear filtering of the texture
// correct (Wittenbrink et al. 1998): the rgba8 encoding and the reference use it. The bc3
// encoding stores straight colour instead and the shader premultiplies after filtering:
// premultiplied colour at low opacity is a few levels (skin at alpha 3/255 is 0..3/255),
// which RGB565's steps of 8/255 round away, darkening and tinting every ray that crosses
// it; straight colour keeps all 8 bits of hue whatever the opacity. The filter of straight
// colour times the filter of opacity is not the filter of their product, so the stored colour
// is an opacity-weighted local mean (classify_straight) that makes it close.
#pragma once
#include "classify/scalar_fields.h"
#include "classify/transfer_function.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

// The value range that a "normalized" TF's [0, 1] maps to: the volume's own finite range.
ValueRange normalization_range(const Volume& v);

// One TF sample, premultiplied and quantised the way classify() stores it.
std::array<uint8_t, 4> classify_value(const TransferFunction& tf, float value, ValueRange range);

RgbaVolume classify(const Volume& v, const TransferFunction& tf, WorkerPool& pool);

// The texels classify(v, ...) holds in region `r`, made from r alone; `range` is the whole
// volume's normalization_range (a normalized TF spans it, not the region's).
RgbaVolume classify_region(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                           WorkerPool& pool);
// The same into `out`, whose storage is kept where it is large enough: a caller classifying
// slab after slab reuses one buffer (fresh pages cost a VM more than the classification).
void classify_region_into(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                          WorkerPool& pool, RgbaVolume& out);

// Straight colour, opacity-weighted over each voxel's neighbourhood, and opacity (the byte
// classify() stores).
RgbaVolume classify_straight(const Volume& v, const TransferFunction& tf, WorkerPool& pool);

// The texels classify_straight(v, ...) holds in region `r`, byte for byte, made from r and the
// little around it they depend on (one voxel, and the 4x4 tiles of the unseen-colour fill).
RgbaVolume classify_straight_region(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                                    WorkerPool& pool);
// Buffers of classify_straight_region kept from slab to slab.
struct StraightScratch {
    RgbaVolume exact, tiles, cut;
    std::vector<uint8_t> unseen;
    std::vector<int32_t> extents;  // per apron row: first and last column with opacity (-1: none)
};
// The same texels in one of `scratch`'s buffers (valid until its next use).
const RgbaVolume& classify_straight_region(const Volume& v, const Region& r, const TransferFunction& tf,
                                           ValueRange range, WorkerPool& pool, StraightScratch& scratch);

// Premultiplied texels from straight ones (rgb * a, rounded): what a straight-colour texture
// shows, for references of decoded textures.
RgbaVolume premultiply(const RgbaVolume& straight);
// Straight colour from premultiplied texels (rgb / a, rounded; transparent texels keep 0):
// only for textures whose TF is gone (a pre-classified KTX2 file), since the low-opacity
// colours it recovers carry the premultiplied bytes' rounding.
RgbaVolume unpremultiply(const RgbaVolume& premultiplied);

}  // namespace voltex

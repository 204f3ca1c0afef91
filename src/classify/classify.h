// Classification: scalar volume -> premultiplied RGBA8 through a transfer function, in the
// worker pool. Premultiplied (opacity-weighted) colour is what makes trilinear filtering of
// the texture correct (Wittenbrink et al. 1998).
#pragma once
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

}  // namespace voltex

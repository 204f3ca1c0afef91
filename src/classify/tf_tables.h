// The transfer function as the shader reads it for scalar textures: a 1-D table over the
// scalar window, and the pre-integrated 2-D table (Engel, Kraus and Ertl, "High-quality
// pre-integrated volume rendering using hardware-accelerated pixel shading", 2001).
//
// Both are RGBA float tables (uploaded as RGBA16F, linearly filtered):
//  - the 1-D table holds the TF itself at kTfTableSize values evenly over the window:
//    straight colour and opacity per unit distance Δ0; the shader corrects the opacity for
//    the distance between slices as it does for pre-classified textures;
//  - the 2-D table holds, for a front scalar sf (x) and a back scalar sb (y), both in
//    window units on kPreintegrationSize values, the colour (premultiplied) and opacity of
//    a slab of one slice spacing through which the scalar runs linearly from sf to sb.
//    Each slab is integrated in up to kMaxSlabSteps front-to-back steps, each step taking
//    the exact mean extinction and colour over its range of values from running sums of the
//    1-D table, so no narrow opacity spike is missed between two entries. The GPU holds it
//    as preintegration_texels (below) give it: straight colour and log2 transmittance.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "classify/scalar_window.h"
#include "util/worker_pool.h"

namespace voltex {

constexpr uint32_t kTfTableSize = 4096;
constexpr uint32_t kPreintegrationSize = 256;
constexpr uint32_t kMaxSlabSteps = 16;

struct TfTable {
    std::vector<std::array<float, 4>> entries;  // kTfTableSize: r, g, b straight; opacity per Δ0
};

struct PreintegrationTable {
    double exponent = 0;                        // slab length / Δ0 it was built for
    std::vector<std::array<float, 4>> entries;  // [sb * size + sf]: premultiplied r, g, b; alpha
};

// The TF at kTfTableSize data values evenly over the window (the first at w.lo, the last at
// w.hi).
TfTable make_tf_table(const TransferFunction& tf, const ScalarWindow& w, ValueRange data);

// The slab table for slabs of `exponent` = slice spacing / Δ0, rows in the pool.
PreintegrationTable make_preintegration_table(const TfTable& table, double exponent, WorkerPool& pool);

// One slab as the table computes it, for scalars sf, sb in [0, 1] (tests and the reference).
std::array<double, 4> integrate_slab(const TfTable& table, double sf, double sb, double exponent);

// The 2-D table as the shader reads it: each slab's straight colour (premultiplied colour over
// opacity) and log2 of its transmittance, log2(1 - alpha) <= 0, so that the opacity of a path
// k times the table's is 1 - exp2(k L) and its colour the straight colour times that: one
// exp2 a slab in the shader, where alpha and premultiplied colour took a pow and a division.
// A transparent slab has no colour of its own; it takes the TF's colour at its mean scalar,
// so that filtering between it and a visible neighbour keeps the neighbour's hue.
std::vector<std::array<float, 4>> preintegration_texels(const PreintegrationTable& p, const TfTable& table);

}  // namespace voltex

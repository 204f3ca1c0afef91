// What scalar textures are made of: a region of a volume's scalars quantised over its
// scalar window, and the gradient for shading.
//
// The gradient is central differences on the scalars as read (not the quantised ones), in
// widths of the volume's value range per voxel, with indices clamped at the volume's faces;
// computed over the whole volume, so a brick's border voxels hold what its neighbour holds.
// The shader shades in proportion to a fade m = min(1, |g| / kFullShadeGradient), so
// homogeneous regions, where the gradient is noise, stay unshaded. The unit is the value
// range, not the window or the TF, so neither the encoding nor a TF edit changes how a
// volume is shaded.
//
// bc3-gradient stores v = g / s, its length clamped to 1, as the bytes kGradientZero + 127 v
// (the shader decodes v = (byte - kGradientZero) / 127), with s the volume's gradient scale
// (gradient_scale below): linear in g, so
// the texture unit's trilinear filtering of it gives the gradient of the filtered field
// (central differences commute with the interpolation) wherever it is not clamped, as the
// reference computes it. A stored direction-times-fade, filtered, shrank where directions
// turn and lost 2 to 3 dB. The zero of each channel is a value BC3's RGB565 endpoints hold
// exactly (red and blue 5 bits: 132, green 6 bits: 130), so a homogeneous block decodes to
// no gradient at all instead of a step-sized one.
#pragma once
#include <array>

#include <glm/glm.hpp>

#include "classify/scalar_window.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/scalar_texels.h"
#include "volume/volume.h"

namespace voltex {

// A change of this share of the value range per voxel shades fully: CT skin and bone edges
// (0.1-0.2 of a 4000 HU range) and MRI tissue boundaries do, CT noise (about 0.002) stays
// flat. Chosen by eye on the CT head, the engine and the MRI brain.
constexpr double kFullShadeGradient = 0.05;
constexpr int kGradientZero[3] = {132, 130, 132};

// The region's scalars as 16-bit texels over the window.
ScalarTexels quantise_region(const Volume& v, const Region& r, const ScalarWindow& w, WorkerPool& pool);
// Their 8-bit texels (to_unorm8 of each) into `out` (the region's voxel count of bytes, x
// fastest): what r8 and bc4 store, without the 16-bit copy.
void quantise_region_8bit(const Volume& v, const Region& r, const ScalarWindow& w, WorkerPool& pool, uint8_t* out);

// Width of a value range as the gradient's unit (1 for a constant volume).
double range_width(ValueRange range);

// The gradient at voxel (x, y, z) in range widths per voxel, in the volume's index axes.
glm::dvec3 shading_gradient(const Volume& v, double range_width, uint32_t x, uint32_t y, uint32_t z);

// The scale s of bc3-gradient: the 90th percentile of the gradient lengths that shade
// (over a twentieth of the full-shade gradient), at least the full-shade gradient. The
// 5- and 6-bit components of BC3 then spend their steps on the gradients the volume has.
// Measured with one fixed scale for all, the MRI brain wanted 0.1 and the CT head crop
// 0.25 of the range per voxel (shaded bc3-gradient 39.1 against 34.3 dB, 33.7 against
// 32.5 dB); their 90th percentiles are 0.094 and 0.15; the 99th (0.46, 0.29) lost 4.5 dB
// on the MRI (its skull-stripped edge holds the largest gradients).
double gradient_scale(const Volume& v, ValueRange range);

// bc3-gradient texels of the region: RGB = the stored gradient (above), A = the scalar over
// the window.
RgbaVolume gradient_texels(const Volume& v, const Region& r, const ScalarWindow& w, ValueRange range,
                           double scale, WorkerPool& pool);

}  // namespace voltex

// Image metrics for render tests and the quality/size trade-off sweep.
//
// All metrics use R, G and B (alpha is ignored) on a 0..255 scale, whether the images are
// 8-bit or float, so a tolerance or a PSNR means the same thing for both.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "util/png_io.h"

namespace voltex {

struct ImageDiff {
    double rmse = 0;  // root mean square difference over every R, G, B sample
    double psnr = std::numeric_limits<double>::infinity();  // dB for peak 255; inf if identical
    double max_abs = 0;                                     // largest |a - b| over every sample
    double ssim = 1;  // mean SSIM of luma (Gaussian 11x11 window, sigma 1.5, K1 .01, K2 .03)
    uint64_t pixels_over_tolerance = 0;  // pixels with any channel differing by > tolerance
};

// Throws voltex::Error if the images differ in size. `tolerance` is on the 0..255 scale.
ImageDiff compare_images(const Rgba8Image& a, const Rgba8Image& b, double tolerance = 0);

// Float images: width * height * 3 values (R, G, B per pixel, rows top to bottom), nominally
// in [0, 1]. Values are multiplied by 255 but neither clamped nor rounded, so a float
// reference is compared without quantisation error. Throws voltex::Error on a size mismatch.
ImageDiff compare_images(const std::vector<float>& a_rgb, const std::vector<float>& b_rgb,
                         uint32_t width, uint32_t height, double tolerance = 0);

// Conversions between the two forms, e.g. to compare an 8-bit render with a float reference
// or to save a float reference as PNG (rounded, clamped to [0, 1], alpha 255).
std::vector<float> rgb_from_rgba8(const Rgba8Image& image);
Rgba8Image rgba8_from_rgb(const std::vector<float>& rgb, uint32_t width, uint32_t height);

// |a - b| per channel times `amplify` (clamped to 255), alpha 255: black where the images
// agree, so small differences become visible when a failing test writes it out.
Rgba8Image diff_image(const Rgba8Image& a, const Rgba8Image& b, int amplify = 1);

}  // namespace voltex

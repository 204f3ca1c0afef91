// Image metrics for render tests and the quality/size trade-off sweep.
//
// All metrics use R, G and B (alpha is ignored) on a 0..255 scale, whether the images are
// 8-bit or float, so a tolerance or a PSNR means the same thing for both.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "util/png_io.h"

namespace voltex {

struct ImageDiff {
    uint32_t width = 0, height = 0;
    double rmse = 0;  // root mean square difference over every R, G, B sample
    double psnr = std::numeric_limits<double>::infinity();  // dB for peak 255; inf if identical
    double max_abs = 0;                                     // largest |a - b| over every sample
    std::array<double, 3> max_abs_channel{};                // the same per R, G, B
    // Mean of a - b per R, G, B: a bias, which RMSE cannot show (a driver rounding every
    // blend down looks like noise in RMSE but is a steady negative mean here).
    std::array<double, 3> mean_signed{};
    double ssim = 1;  // mean SSIM of luma (Gaussian 11x11 window, sigma 1.5, K1 .01, K2 .03)
    double tolerance = 0;                // what pixels_over_tolerance was counted against
    uint64_t pixels_over_tolerance = 0;  // pixels with any channel differing by > tolerance

    uint64_t pixels() const { return uint64_t(width) * height; }
    double fraction_over_tolerance() const {
        return pixels() ? double(pixels_over_tolerance) / double(pixels()) : 0.0;
    }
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

// What pixels over the tolerance are painted in a marked diff image, and the outline drawn
// kDiffOutlineDistance pixels around them. Nothing else in that image can have either colour
// (see marked_diff_image), so a reader or a test can find them.
inline constexpr std::array<uint8_t, 3> kDiffMarker{255, 0, 255};
inline constexpr std::array<uint8_t, 3> kDiffOutline{255, 255, 0};
inline constexpr int kDiffOutlineDistance = 4;

// A diff image for a person reviewing a failed regression: `expected` dimmed to a quarter so
// the picture is recognisable, plus the largest channel difference times `amplify` in grey,
// every pixel differing by more than `tolerance` (as in compare_images) in kDiffMarker, and
// a one-pixel outline in kDiffOutline at Chebyshev distance kDiffOutlineDistance around the
// marked pixels, so that even one changed pixel in a large image is found at a glance.
// Alpha 255. Throws voltex::Error on a size mismatch.
Rgba8Image marked_diff_image(const Rgba8Image& expected, const Rgba8Image& actual,
                             double tolerance, int amplify = 8);

}  // namespace voltex

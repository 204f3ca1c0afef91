#include "util/image_verdict.h"

#include <cmath>
#include <cstdio>

#include "util/error.h"

namespace voltex {
namespace {

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
    return buf;
}

// Enough digits that a fraction of one pixel in a million is not shown as 0%.
std::string percent(double fraction) {
    double p = fraction * 100;
    if (p == 0 || p >= 1) return fixed(p, 2) + "%";
    return fixed(p, 4) + "%";
}

// Integral tolerances, the usual case, print without decimals.
std::string number(double v) {
    if (v == std::floor(v) && std::abs(v) < 1e15) return fixed(v, 0);
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
}

std::string size_text(uint32_t w, uint32_t h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void check_tolerance(const ImageTolerance& t, const std::string& prefix, char sep) {
    if (!(t.max_diff >= 0 && t.max_diff <= 255))
        throw Error(prefix + "max" + sep + "diff: must be from 0 to 255 (a channel difference on the 0..255 scale)");
    if (!(t.max_fraction >= 0 && t.max_fraction <= 1))
        throw Error(prefix + "max" + sep +
                    "fraction: must be from 0 to 1 (a fraction of the pixels, not a percentage)");
    if (t.min_psnr && !(*t.min_psnr > 0 && std::isfinite(*t.min_psnr)))
        throw Error(prefix + "psnr: must be a positive number of dB");
}

std::string psnr_text(double psnr) { return std::isinf(psnr) ? "inf" : fixed(psnr, 1) + " dB"; }

ImageVerdict judge_images(const Rgba8Image& expected, const Rgba8Image& actual,
                          const ImageTolerance& tolerance) {
    ImageVerdict v;
    v.tolerance = tolerance;
    v.expected_width = expected.width;
    v.expected_height = expected.height;
    v.actual_width = actual.width;
    v.actual_height = actual.height;
    v.same_size = expected.width == actual.width && expected.height == actual.height;
    if (!v.same_size) {
        v.summary = "sizes differ: expected " + size_text(expected.width, expected.height) + ", actual " +
                    size_text(actual.width, actual.height);
        return v;
    }
    v.diff = compare_images(actual, expected, tolerance.max_diff);
    const ImageDiff& d = v.diff;
    // Counted, not compared as fractions, so "--max-fraction 0" means not one pixel whatever
    // rounding the division does.
    const bool pixels_ok = double(d.pixels_over_tolerance) <= tolerance.max_fraction * double(d.pixels());
    const bool psnr_ok = !tolerance.min_psnr || d.psnr >= *tolerance.min_psnr;
    v.pass = pixels_ok && psnr_ok;
    if (d.max_abs == 0) {
        v.summary = "identical (" + size_text(d.width, d.height) + ")";
        return v;
    }
    std::string s = std::to_string(d.pixels_over_tolerance) + " pixel(s) (" + percent(d.fraction_over_tolerance()) +
                    ") over max-diff " + number(tolerance.max_diff);
    if (tolerance.max_fraction > 0) s += " (tolerance " + percent(tolerance.max_fraction) + ")";
    s += ", max " + number(d.max_abs) + ", PSNR " + psnr_text(d.psnr);
    if (tolerance.min_psnr) s += " (tolerance psnr >= " + number(*tolerance.min_psnr) + ")";
    v.summary = s;
    return v;
}

}  // namespace voltex

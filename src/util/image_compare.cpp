#include "util/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "util/error.h"

namespace voltex {
namespace {

std::string size_text(uint32_t w, uint32_t h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

void check_same_size(const Rgba8Image& a, const Rgba8Image& b) {
    if (a.width != b.width || a.height != b.height) {
        throw Error("cannot compare images of different sizes: " + size_text(a.width, a.height) +
                    " and " + size_text(b.width, b.height));
    }
    if (a.rgba.size() != std::size_t(a.width) * a.height * 4 || b.rgba.size() != a.rgba.size()) {
        throw Error("image buffer size does not match its width and height");
    }
}

// Both images as interleaved RGB on the 0..255 scale; every metric is computed from this.
struct Rgb255 {
    std::vector<double> a, b;
    uint32_t width = 0, height = 0;
};

std::vector<double> luma(const std::vector<double>& rgb) {
    // Rec. 601 weights, as in the reference SSIM implementation's rgb2gray.
    std::vector<double> y(rgb.size() / 3);
    for (std::size_t i = 0; i < y.size(); ++i) {
        y[i] = 0.299 * rgb[3 * i] + 0.587 * rgb[3 * i + 1] + 0.114 * rgb[3 * i + 2];
    }
    return y;
}

double ssim_from_moments(double mx, double my, double vx, double vy, double cxy) {
    constexpr double kC1 = (0.01 * 255) * (0.01 * 255);
    constexpr double kC2 = (0.03 * 255) * (0.03 * 255);
    return ((2 * mx * my + kC1) * (2 * cxy + kC2)) / ((mx * mx + my * my + kC1) * (vx + vy + kC2));
}

// Wang et al. (2004): SSIM of each 11x11 Gaussian-weighted window lying wholly inside the
// image, averaged. Images smaller than the window get one window covering all pixels.
double mean_ssim(const std::vector<double>& x, const std::vector<double>& y, uint32_t w,
                 uint32_t h) {
    constexpr int kWin = 11;
    constexpr double kSigma = 1.5;
    std::size_t n = x.size();
    if (n == 0) return 1;

    if (w < uint32_t(kWin) || h < uint32_t(kWin)) {
        double mx = 0, my = 0;
        for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
        mx /= double(n), my /= double(n);
        double vx = 0, vy = 0, cxy = 0;
        for (std::size_t i = 0; i < n; ++i) {
            vx += (x[i] - mx) * (x[i] - mx);
            vy += (y[i] - my) * (y[i] - my);
            cxy += (x[i] - mx) * (y[i] - my);
        }
        return ssim_from_moments(mx, my, vx / double(n), vy / double(n), cxy / double(n));
    }

    double weights[kWin];
    double sum = 0;
    for (int i = 0; i < kWin; ++i) {
        double d = i - kWin / 2;
        weights[i] = std::exp(-d * d / (2 * kSigma * kSigma));
        sum += weights[i];
    }
    for (double& wt : weights) wt /= sum;

    // The window is separable: filter rows first into (w-10) x h maps of the five moments,
    // then columns, visiting each output window once.
    std::size_t ow = w - kWin + 1, oh = h - kWin + 1;
    enum { X, Y, XX, YY, XY, kMoments };
    std::vector<double> rows[kMoments];
    for (auto& r : rows) r.assign(ow * h, 0.0);
    for (std::size_t py = 0; py < h; ++py) {
        for (std::size_t px = 0; px < ow; ++px) {
            double m[kMoments] = {};
            for (int k = 0; k < kWin; ++k) {
                std::size_t i = py * w + px + k;
                double wt = weights[k];
                m[X] += wt * x[i];
                m[Y] += wt * y[i];
                m[XX] += wt * x[i] * x[i];
                m[YY] += wt * y[i] * y[i];
                m[XY] += wt * x[i] * y[i];
            }
            for (int j = 0; j < kMoments; ++j) rows[j][py * ow + px] = m[j];
        }
    }
    double total = 0;
    for (std::size_t py = 0; py < oh; ++py) {
        for (std::size_t px = 0; px < ow; ++px) {
            double m[kMoments] = {};
            for (int k = 0; k < kWin; ++k) {
                std::size_t i = (py + k) * ow + px;
                for (int j = 0; j < kMoments; ++j) m[j] += weights[k] * rows[j][i];
            }
            total += ssim_from_moments(m[X], m[Y], m[XX] - m[X] * m[X], m[YY] - m[Y] * m[Y],
                                       m[XY] - m[X] * m[Y]);
        }
    }
    return total / double(ow * oh);
}

ImageDiff compare(const Rgb255& img, double tolerance) {
    ImageDiff d;
    d.width = img.width;
    d.height = img.height;
    d.tolerance = tolerance;
    std::size_t samples = img.a.size();
    if (samples == 0) return d;
    double sum_sq = 0;
    std::array<double, 3> sum_signed{};
    for (std::size_t p = 0; p < samples; p += 3) {
        double worst = 0;
        for (std::size_t c = 0; c < 3; ++c) {
            double signed_diff = img.a[p + c] - img.b[p + c];
            double diff = std::abs(signed_diff);
            sum_sq += diff * diff;
            sum_signed[c] += signed_diff;
            d.max_abs_channel[c] = std::max(d.max_abs_channel[c], diff);
            worst = std::max(worst, diff);
        }
        d.max_abs = std::max(d.max_abs, worst);
        if (worst > tolerance) ++d.pixels_over_tolerance;
    }
    for (std::size_t c = 0; c < 3; ++c) d.mean_signed[c] = sum_signed[c] / double(samples / 3);
    double mse = sum_sq / double(samples);
    d.rmse = std::sqrt(mse);
    d.psnr =
        mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse);
    d.ssim = mean_ssim(luma(img.a), luma(img.b), img.width, img.height);
    return d;
}

std::vector<double> rgb255_from_rgba8(const Rgba8Image& image) {
    std::vector<double> rgb(std::size_t(image.width) * image.height * 3);
    for (std::size_t p = 0; p < rgb.size() / 3; ++p) {
        for (std::size_t c = 0; c < 3; ++c) rgb[3 * p + c] = image.rgba[4 * p + c];
    }
    return rgb;
}

}  // namespace

ImageDiff compare_images(const Rgba8Image& a, const Rgba8Image& b, double tolerance) {
    check_same_size(a, b);
    return compare({rgb255_from_rgba8(a), rgb255_from_rgba8(b), a.width, a.height}, tolerance);
}

ImageDiff compare_images(const std::vector<float>& a_rgb, const std::vector<float>& b_rgb,
                         uint32_t width, uint32_t height, double tolerance) {
    std::size_t expected = std::size_t(width) * height * 3;
    if (a_rgb.size() != expected || b_rgb.size() != expected) {
        throw Error("cannot compare float images: expected " + std::to_string(expected) +
                    " values for " + size_text(width, height) + " RGB, got " +
                    std::to_string(a_rgb.size()) + " and " + std::to_string(b_rgb.size()));
    }
    Rgb255 img{std::vector<double>(expected), std::vector<double>(expected), width, height};
    for (std::size_t i = 0; i < expected; ++i) {
        img.a[i] = double(a_rgb[i]) * 255.0;
        img.b[i] = double(b_rgb[i]) * 255.0;
    }
    return compare(img, tolerance);
}

std::vector<float> rgb_from_rgba8(const Rgba8Image& image) {
    std::vector<float> rgb(std::size_t(image.width) * image.height * 3);
    for (std::size_t p = 0; p < rgb.size() / 3; ++p) {
        for (std::size_t c = 0; c < 3; ++c) rgb[3 * p + c] = float(image.rgba[4 * p + c]) / 255.0f;
    }
    return rgb;
}

Rgba8Image rgba8_from_rgb(const std::vector<float>& rgb, uint32_t width, uint32_t height) {
    std::size_t pixels = std::size_t(width) * height;
    if (rgb.size() != pixels * 3) {
        throw Error("float image has " + std::to_string(rgb.size()) + " values, expected " +
                    std::to_string(pixels * 3) + " for " + size_text(width, height) + " RGB");
    }
    Rgba8Image image{width, height, std::vector<uint8_t>(pixels * 4, 255)};
    for (std::size_t p = 0; p < pixels; ++p) {
        for (std::size_t c = 0; c < 3; ++c) {
            float v = rgb[3 * p + c];
            if (!(v >= 0.0f)) v = 0.0f;  // also catches NaN, so a broken render shows black
            image.rgba[4 * p + c] = static_cast<uint8_t>(std::lround(std::min(v, 1.0f) * 255.0f));
        }
    }
    return image;
}

Rgba8Image diff_image(const Rgba8Image& a, const Rgba8Image& b, int amplify) {
    check_same_size(a, b);
    amplify = std::max(amplify, 1);
    Rgba8Image out{a.width, a.height, std::vector<uint8_t>(a.rgba.size(), 255)};
    for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
        for (std::size_t c = p; c < p + 3; ++c) {
            int diff = std::abs(int(a.rgba[c]) - int(b.rgba[c])) * amplify;
            out.rgba[c] = static_cast<uint8_t>(std::min(diff, 255));
        }
    }
    return out;
}

namespace {

// Pixels within Chebyshev distance r of a set pixel: a box filter, separable, by prefix sums.
std::vector<uint8_t> dilate(const std::vector<uint8_t>& mask, std::size_t w, std::size_t h, std::size_t r) {
    auto pass = [r](const std::vector<uint8_t>& in, std::size_t n, std::size_t lines, std::size_t step,
                    std::size_t stride) {
        std::vector<uint8_t> out(in.size(), 0);
        std::vector<std::size_t> prefix(n + 1);
        for (std::size_t line = 0; line < lines; ++line) {
            const std::size_t base = line * stride;
            for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + in[base + i * step];
            for (std::size_t i = 0; i < n; ++i) {
                const std::size_t lo = i > r ? i - r : 0, hi = std::min(n, i + r + 1);
                out[base + i * step] = prefix[hi] > prefix[lo];
            }
        }
        return out;
    };
    return pass(pass(mask, w, h, 1, w), h, w, w, 1);
}

}  // namespace

Rgba8Image marked_diff_image(const Rgba8Image& expected, const Rgba8Image& actual,
                             double tolerance, int amplify) {
    check_same_size(expected, actual);
    amplify = std::max(amplify, 1);
    const std::size_t pixels = std::size_t(expected.width) * expected.height;
    Rgba8Image out{expected.width, expected.height, std::vector<uint8_t>(expected.rgba.size(), 255)};
    std::vector<uint8_t> over(pixels, 0);
    for (std::size_t i = 0; i < pixels; ++i) {
        const std::size_t p = 4 * i;
        int worst = 0;
        for (std::size_t c = p; c < p + 3; ++c)
            worst = std::max(worst, std::abs(int(expected.rgba[c]) - int(actual.rgba[c])));
        over[i] = double(worst) > tolerance;
        // Neither colour can occur here: both have red 255 with green or blue 0, while a dimmed
        // channel is at most 63 and any grey above 0 lifts green and blue too.
        const int grey = std::min(worst * amplify, 255);
        for (std::size_t c = p; c < p + 3; ++c)
            out.rgba[c] = static_cast<uint8_t>(std::min(expected.rgba[c] / 4 + grey, 255));
    }
    const auto paint = [&](std::size_t i, const std::array<uint8_t, 3>& colour) {
        for (std::size_t c = 0; c < 3; ++c) out.rgba[4 * i + c] = colour[c];
    };
    const std::size_t r = kDiffOutlineDistance;
    const auto outer = dilate(over, expected.width, expected.height, r);
    const auto inner = dilate(over, expected.width, expected.height, r - 1);
    for (std::size_t i = 0; i < pixels; ++i) {
        if (over[i]) paint(i, kDiffMarker);
        else if (outer[i] && !inner[i]) paint(i, kDiffOutline);
    }
    return out;
}

}  // namespace voltex

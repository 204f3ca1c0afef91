#include "classify/scalar_window.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace voltex {
namespace {

// The window rule's margin on each side of the visible support, in widths of the support.
// Measured on the CT head with a 120 HU opacity spike at the bone surface (bc4, pre-integrated,
// spacing 0.5, against the reference of the original values): 2 widths 24.9 dB, 6 widths
// 33.5 dB, the whole range 33.0 dB. Narrower margins clamp the soft tissue and bone beside
// the spike too close to it, and the surface between them thickens.
constexpr double kMarginWidths = 6.0;

// Data value of TF coordinate x.
double data_of(const TransferFunction& tf, double x, ValueRange data) {
    if (tf.space == TransferFunction::Space::Data) return x;
    return double(data.min) + x * (double(data.max) - double(data.min));
}

}  // namespace

double ScalarWindow::to_unit(double v) const { return std::clamp((v - lo) / (hi - lo), 0.0, 1.0); }

Rgba evaluate_at(const TransferFunction& tf, double v, ValueRange data) {
    double x = v;
    if (tf.space == TransferFunction::Space::Normalized) {
        const double span = double(data.max) - double(data.min);
        x = span > 0 ? (v - data.min) / span : 0.0;
    }
    return evaluate(tf, float(x));
}

std::optional<ValueInterval> visible_support(const TransferFunction& tf, ValueRange data) {
    // Opacity is piecewise linear between its points and constant beyond the ends, so it is
    // positive on the open segments next to a positive point, and beyond an end point that
    // is positive.
    const auto& op = tf.opacity;
    const double dmin = data.min, dmax = data.max;
    double lo = INFINITY, hi = -INFINITY;
    auto take = [&](double a, double b) {  // (a, b) has opacity > 0, clipped to the data
        a = std::max(a, dmin), b = std::min(b, dmax);
        if (a > b) return;
        lo = std::min(lo, a), hi = std::max(hi, b);
    };
    if (op.front()[1] > 0) take(-INFINITY, data_of(tf, op.front()[0], data));
    if (op.back()[1] > 0) take(data_of(tf, op.back()[0], data), INFINITY);
    for (std::size_t i = 0; i + 1 < op.size(); ++i)
        if (op[i][1] > 0 || op[i + 1][1] > 0) take(data_of(tf, op[i][0], data), data_of(tf, op[i + 1][0], data));
    if (op.size() == 1 && op[0][1] > 0) take(-INFINITY, INFINITY);
    if (lo > hi) return std::nullopt;
    return ValueInterval{lo, hi};
}

bool any_visible(const TransferFunction& tf, ValueRange data, double v0, double v1) {
    auto s = visible_support(tf, data);
    if (!s || v1 < s->lo || v0 > s->hi) return false;
    // Inside the hull of the support there may be transparent gaps (two bumps); test the
    // opacity at the interval's ends and at every TF point inside it: piecewise linear, so
    // it is 0 on [v0, v1] only if it is 0 at all of those.
    if (evaluate_at(tf, v0, data).a > 0 || evaluate_at(tf, v1, data).a > 0) return true;
    for (const auto& p : tf.opacity) {
        double x = data_of(tf, p[0], data);
        if (x > v0 && x < v1 && p[1] > 0) return true;
    }
    return false;
}

ScalarWindow scalar_window(const TransferFunction& tf, ValueRange data, int bits) {
    const double dmin = data.min, dmax = data.max;
    ScalarWindow full{dmin, dmax > dmin ? dmax : dmin + 1};
    if (bits >= 16) return full;
    auto s = visible_support(tf, data);
    if (!s) return full;
    const double width = s->hi - s->lo, range = dmax - dmin;
    // A support of one value (a step) still needs a window of some width.
    const double margin = std::max(kMarginWidths * width, 1e-3 * range);
    ScalarWindow w{std::max(dmin, s->lo - margin), std::min(dmax, s->hi + margin)};
    if (!(w.hi > w.lo)) return full;
    return w;
}

bool window_fits(const ScalarWindow& w, const TransferFunction& tf, ValueRange data) {
    auto s = visible_support(tf, data);
    if (!s) return true;
    // Opacity at the clamp points must be 0, or a value beyond them that the TF shows
    // differently would be shown as the end value: the support must lie inside the window,
    // or touch an end of the window that is also an end of the data.
    const bool lo_ok = s->lo > w.lo || w.lo <= data.min;
    const bool hi_ok = s->hi < w.hi || w.hi >= data.max;
    return lo_ok && hi_ok;
}

std::string window_text(const ScalarWindow& w, ValueRange data) {
    char b[160];
    const bool whole = w.lo <= data.min && w.hi >= data.max;
    std::snprintf(b, sizeof b, "window %g .. %g (%s)", w.lo, w.hi,
                  whole ? "the data range" : "the TF's visible values and a margin");
    return b;
}

}  // namespace voltex

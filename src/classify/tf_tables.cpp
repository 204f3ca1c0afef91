#include "classify/tf_tables.h"

#include <algorithm>
#include <cmath>

namespace voltex {
namespace {

// Running sums of extinction and of extinction-weighted colour over the 1-D table, taken
// as piecewise linear between entries: sum[i] is the integral from entry 0 to entry i, in
// entries (multiply by 1 / (size - 1) for window units).
struct RunningSums {
    std::vector<double> tau;                 // extinction per Δ0: -ln(1 - opacity)
    std::vector<std::array<double, 4>> sum;  // integral of tau*r, tau*g, tau*b, tau
};

double extinction(double opacity) { return -std::log1p(-std::min(opacity, 1.0 - 1e-7)); }

RunningSums running_sums(const TfTable& t) {
    RunningSums s;
    const std::size_t n = t.entries.size();
    s.tau.resize(n);
    s.sum.assign(n, {0, 0, 0, 0});
    for (std::size_t i = 0; i < n; ++i) s.tau[i] = extinction(t.entries[i][3]);
    for (std::size_t i = 1; i < n; ++i) {
        // Trapezoids: tau and tau*c are taken linear between the two entries.
        for (int c = 0; c < 3; ++c)
            s.sum[i][c] = s.sum[i - 1][c] +
                          0.5 * (s.tau[i - 1] * t.entries[i - 1][c] + s.tau[i] * t.entries[i][c]);
        s.sum[i][3] = s.sum[i - 1][3] + 0.5 * (s.tau[i - 1] + s.tau[i]);
    }
    return s;
}

// Integral from 0 to x (in entries, fractional) of tau*c (c = 0..2) and tau (c = 3).
std::array<double, 4> integral_to(const RunningSums& s, const TfTable& t, double x) {
    const double last = double(s.tau.size() - 1);
    x = std::clamp(x, 0.0, last);
    const std::size_t i = std::min(std::size_t(x), s.tau.size() - 2);
    const double f = x - double(i);
    // The integral over [i, i + f] of the linear pieces.
    std::array<double, 4> out = s.sum[i];
    const double t0 = s.tau[i], t1 = s.tau[i + 1];
    const double tf = t0 + f * (t1 - t0);
    for (int c = 0; c < 3; ++c) {
        const double a = t0 * t.entries[i][c], b = t1 * t.entries[i + 1][c];
        out[c] += 0.5 * f * (a + (a + f * (b - a)));
    }
    out[3] += 0.5 * f * (t0 + tf);
    return out;
}

// TF at x entries (linear between entries): tau, and straight colour.
std::array<double, 4> at_entry(const RunningSums& s, const TfTable& t, double x) {
    const double last = double(s.tau.size() - 1);
    x = std::clamp(x, 0.0, last);
    const std::size_t i = std::min(std::size_t(x), s.tau.size() - 2);
    const double f = x - double(i);
    std::array<double, 4> out;
    for (int c = 0; c < 3; ++c) out[c] = t.entries[i][c] + f * (t.entries[i + 1][c] - t.entries[i][c]);
    out[3] = s.tau[i] + f * (s.tau[i + 1] - s.tau[i]);
    return out;
}

std::array<double, 4> slab(const RunningSums& s, const TfTable& t, double sf, double sb, double exponent) {
    const double last = double(s.tau.size() - 1);
    const double xf = sf * last, xb = sb * last;
    // One step per table entry crossed, at most kMaxSlabSteps, and one for a constant slab.
    const int steps = int(std::clamp(std::ceil(std::abs(xb - xf) / (last / (kPreintegrationSize - 1))), 1.0,
                                     double(kMaxSlabSteps)));
    double r = 0, g = 0, b = 0, alpha = 0;
    std::array<double, 4> prev = integral_to(s, t, xf);
    for (int k = 0; k < steps && alpha < 1.0 - 1e-9; ++k) {
        const double x1 = xf + (xb - xf) * double(k + 1) / steps;
        const double x0 = xf + (xb - xf) * double(k) / steps;
        std::array<double, 4> mean;  // mean tau*c and tau over the step's values
        std::array<double, 4> next = integral_to(s, t, x1);
        if (std::abs(x1 - x0) < 1e-9) {
            std::array<double, 4> v = at_entry(s, t, x0);
            mean = {v[3] * v[0], v[3] * v[1], v[3] * v[2], v[3]};
        } else {
            for (int c = 0; c < 4; ++c) mean[c] = (next[c] - prev[c]) / (x1 - x0);
        }
        prev = next;
        const double depth = mean[3] * exponent / steps;
        const double a = -std::expm1(-depth);
        // Colour of the step: the extinction-weighted mean colour, times its opacity.
        const double w = mean[3] > 0 ? a / mean[3] : 0;
        r += (1 - alpha) * mean[0] * w;
        g += (1 - alpha) * mean[1] * w;
        b += (1 - alpha) * mean[2] * w;
        alpha += (1 - alpha) * a;
    }
    return {r, g, b, alpha};
}

}  // namespace

TfTable make_tf_table(const TransferFunction& tf, const ScalarWindow& w, ValueRange data) {
    TfTable t;
    t.entries.resize(kTfTableSize);
    for (uint32_t i = 0; i < kTfTableSize; ++i) {
        Rgba c = evaluate_at(tf, w.from_unit(double(i) / (kTfTableSize - 1)), data);
        t.entries[i] = {c.r, c.g, c.b, c.a};
    }
    return t;
}

PreintegrationTable make_preintegration_table(const TfTable& table, double exponent, WorkerPool& pool) {
    PreintegrationTable p;
    p.exponent = exponent;
    const uint32_t n = kPreintegrationSize;
    p.entries.resize(std::size_t(n) * n);
    const RunningSums s = running_sums(table);
    pool.parallel_for(n, 8, [&](std::size_t begin, std::size_t end) {
        for (std::size_t j = begin; j < end; ++j)
            for (uint32_t i = 0; i < n; ++i) {
                std::array<double, 4> v = slab(s, table, double(i) / (n - 1), double(j) / (n - 1), exponent);
                p.entries[j * n + i] = {float(v[0]), float(v[1]), float(v[2]), float(v[3])};
            }
    });
    return p;
}

std::array<double, 4> integrate_slab(const TfTable& table, double sf, double sb, double exponent) {
    return slab(running_sums(table), table, sf, sb, exponent);
}

std::vector<std::array<float, 4>> preintegration_texels(const PreintegrationTable& p, const TfTable& table) {
    const uint32_t n = kPreintegrationSize, m = uint32_t(table.entries.size());
    std::vector<std::array<float, 4>> out(p.entries.size());
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const std::array<float, 4>& e = p.entries[std::size_t(j) * n + i];
            std::array<float, 4>& o = out[std::size_t(j) * n + i];
            const double alpha = std::min(double(e[3]), 1.0 - 1e-7);  // extinction()'s bound
            if (alpha > 0) {
                for (int c = 0; c < 3; ++c) o[c] = float(std::clamp(double(e[c]) / alpha, 0.0, 1.0));
                o[3] = float(std::log2(1.0 - alpha));
            } else {
                // The TF's colour at the slab's mean scalar, linear between table entries.
                const double x = 0.5 * double(i + j) / (n - 1) * (m - 1);
                const uint32_t k = std::min(uint32_t(x), m - 2);
                const double f = x - k;
                for (int c = 0; c < 3; ++c)
                    o[c] = float(table.entries[k][c] + f * (table.entries[k + 1][c] - table.entries[k][c]));
                o[3] = 0;
            }
        }
    return out;
}

}  // namespace voltex

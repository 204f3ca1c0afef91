// `voltex info` text and histograms.
#include "volume/volume_info.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "util/error.h"

namespace voltex {
namespace {

constexpr int kBarWidth = 40;

// Up to 6 significant digits, no trailing zeros: "0.5", "-127.5", "3272".
std::string num(double x) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.6g", x);
    return buf;
}

std::string triple(const std::array<double, 3>& a, const char* sep) {
    return num(a[0]) + sep + num(a[1]) + sep + num(a[2]);
}

// 8388608 -> "8,388,608"
std::string grouped(uint64_t n) {
    std::string digits = std::to_string(n);
    std::string out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

}  // namespace

std::vector<uint64_t> histogram(const Volume& v, int bins, ValueRange range) {
    if (bins < 1) throw Error("histogram needs at least 1 bin, got " + std::to_string(bins));
    if (!(range.min <= range.max)) {
        throw Error("histogram range " + num(range.min) + " .. " + num(range.max) +
                    " is empty");
    }
    std::vector<uint64_t> counts(bins, 0);
    const double width = double(range.max) - double(range.min);
    for_each_value(v, [&](float x) {
        if (!std::isfinite(x) || x < range.min || x > range.max) return;
        int b = 0;
        if (width > 0) {
            b = static_cast<int>((double(x) - range.min) / width * bins);
            b = std::min(b, bins - 1);
        }
        ++counts[b];
    });
    return counts;
}

std::string describe_volume(const Volume& v, int histogram_bins) {
    const ValueRange range = value_range(v);
    double sum = 0;
    uint64_t at_min = 0;
    for_each_value(v, [&](float x) {
        sum += x;
        if (x == range.min) ++at_min;
    });
    const std::size_t n = v.sample_count();
    const double mean = n ? sum / double(n) : 0.0;
    std::array<double, 3> extent{};
    for (int a = 0; a < 3; ++a) extent[a] = v.dims[a] * v.spacing[a];

    std::string s;
    s += "file:          " + v.source + "\n";
    s += "dims:          " + std::to_string(v.dims[0]) + " x " + std::to_string(v.dims[1]) +
         " x " + std::to_string(v.dims[2]) + " (" + grouped(v.voxel_count()) + " voxels)\n";
    s += std::string("type:          ") + voxel_type_name(v.type()) + " (" + grouped(v.sample_bytes()) + " bytes held)\n";
    if (!v.rescale.identity())
        s += "rescale:       value = " + num(v.rescale.slope) + " x stored + " + num(v.rescale.intercept) + "\n";
    s += "spacing:       " + triple(v.spacing, " x ") + "\n";
    s += "origin:        " + triple(v.origin, ", ") + " (corner of voxel 0,0,0)\n";
    s += "physical size: " + triple(extent, " x ") + "\n";
    if (v.index_to_patient) {
        // Rows of the index -> patient (LPS, mm) matrix, and the tilt of the grid against it.
        const glm::dmat4& m = *v.index_to_patient;
        const char* axis[3] = {"L", "P", "S"};
        for (int row = 0; row < 3; ++row)
            s += std::string(row == 0 ? "patient frame: " : "               ") + axis[row] + " = " +
                 num(m[0][row] + 0.0) + " i + " + num(m[1][row] + 0.0) + " j + " + num(m[2][row] + 0.0) + " k + " + num(m[3][row] + 0.0) + "\n";
        const glm::dmat3 r(m);
        double tilt = 0;
        for (int a = 0; a < 3; ++a) {
            const glm::dvec3 c = glm::normalize(r[a]);
            tilt = std::max(tilt, std::acos(std::min(1.0, std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)}))));
        }
        s += "               grid axes up to " + num(tilt * 180.0 / 3.14159265358979323846) +
             " degrees off the patient axes\n";
    } else {
        s += "patient frame: none in the header (placement centre only)\n";
    }
    s += "value range:   " + num(range.min) + " .. " + num(range.max) + "\n";
    s += "mean:          " + num(mean) + "\n";
    s += "at minimum:    " + num(n ? 100.0 * double(at_min) / double(n) : 0.0) +
         "% of voxels\n";

    if (n == 0 || histogram_bins < 1) return s;
    const std::vector<uint64_t> counts = histogram(v, histogram_bins, range);
    const uint64_t largest = *std::max_element(counts.begin(), counts.end());
    s += "histogram (" + std::to_string(histogram_bins) + " bins over " + num(range.min) +
         " .. " + num(range.max) + "):\n";
    const double width = (double(range.max) - range.min) / histogram_bins;
    for (int b = 0; b < histogram_bins; ++b) {
        const double lo = range.min + b * width;
        const double hi = b + 1 == histogram_bins ? double(range.max) : lo + width;
        int bar = largest ? static_cast<int>(std::lround(double(counts[b]) * kBarWidth /
                                                         double(largest)))
                          : 0;
        if (counts[b] > 0) bar = std::max(bar, 1);
        char label[64];
        std::snprintf(label, sizeof(label), "  %12s .. %-12s %14s ", num(lo).c_str(),
                      num(hi).c_str(), grouped(counts[b]).c_str());
        s += label + std::string(bar, '#') + "\n";
    }
    return s;
}

}  // namespace voltex

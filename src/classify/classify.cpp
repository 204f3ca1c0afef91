#include "classify/classify.h"

#include <algorithm>
#include <cmath>

namespace voltex {
namespace {

uint8_t to_byte(float v) {
    return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

// Integer-valued volumes with a modest value range get an exact lookup table: one TF
// evaluation per distinct value instead of one per voxel.
constexpr double kMaxLutEntries = 1 << 20;

}  // namespace

ValueRange normalization_range(const Volume& v) { return value_range(v); }

std::array<uint8_t, 4> classify_value(const TransferFunction& tf, float value, ValueRange range) {
    float x = value;
    if (tf.space == TransferFunction::Space::Normalized) {
        float span = range.max - range.min;
        if (std::isfinite(span))
            x = span > 0 ? (value - range.min) / span : 0.0f;
        else  // a range wider than FLT_MAX (e.g. -FLT_MAX..FLT_MAX): inf / inf would be NaN
            x = float((double(value) - range.min) / (double(range.max) - range.min));
    }
    Rgba c = evaluate(tf, x);
    // rgb*a rounds to at most round(a): premultiplied bytes always satisfy rgb <= a.
    return {to_byte(c.r * c.a), to_byte(c.g * c.a), to_byte(c.b * c.a), to_byte(c.a)};
}

RgbaVolume classify(const Volume& v, const TransferFunction& tf, WorkerPool& pool) {
    // Readers reject NaN and Inf; a volume built in memory must not reach the TF lookup with
    // them either (NaN has no place in it): same error, naming v.source.
    check_finite_values(v);
    RgbaVolume out;
    out.dims = v.dims;
    out.rgba.resize(4 * v.voxel_count());
    ValueRange range = normalization_range(v);

    bool integral = v.type != VoxelType::F32 && std::floor(range.min) == range.min &&
                    double(range.max) - double(range.min) < kMaxLutEntries;
    std::vector<std::array<uint8_t, 4>> lut;
    if (integral) {
        lut.resize(std::size_t(range.max - range.min) + 1);
        for (std::size_t i = 0; i < lut.size(); ++i)
            lut[i] = classify_value(tf, range.min + float(i), range);
    }

    const std::size_t n = v.voxel_count();
    const std::size_t chunk = 1 << 16;
    pool.parallel_for(n, chunk, [&](std::size_t begin, std::size_t end) {
        uint8_t* dst = out.rgba.data() + 4 * begin;
        for (std::size_t i = begin; i < end; ++i, dst += 4) {
            float value = v.values[i];
            std::array<uint8_t, 4> c;
            if (integral) {
                // Readers reject NaN; values outside the range cannot occur for a range
                // computed from the same volume, but clamp so a bad value never reads past.
                double k = std::clamp(double(value) - range.min, 0.0, double(lut.size() - 1));
                c = lut[std::size_t(k)];
            } else {
                c = classify_value(tf, value, range);
            }
            std::copy(c.begin(), c.end(), dst);
        }
    });
    return out;
}

}  // namespace voltex

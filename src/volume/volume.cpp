// Volume basics: type names and sizes, the size checks every reader runs before allocating,
// and the finite-value rule every reader enforces after decoding.
#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "util/error.h"
#include "util/huge_pages.h"

namespace voltex {

const char* voxel_type_name(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return "u8";
        case VoxelType::I8: return "i8";
        case VoxelType::I16: return "i16";
        case VoxelType::U16: return "u16";
        case VoxelType::F32: return "f32";
    }
    return "?";
}

std::size_t voxel_type_size(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return 1;
        case VoxelType::I8: return 1;
        case VoxelType::I16: return 2;
        case VoxelType::U16: return 2;
        case VoxelType::F32: return 4;
    }
    return 0;
}

std::string dims_text(const std::array<int64_t, 3>& dims) {
    return std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
           std::to_string(dims[2]);
}

std::string dims_text(const std::array<uint32_t, 3>& dims) {
    return dims_text(std::array<int64_t, 3>{dims[0], dims[1], dims[2]});
}

void check_dims(const std::array<int64_t, 3>& dims, const std::string& source) {
    for (int64_t d : dims) {
        if (d <= 0) {
            throw file_error(source, "dims " + dims_text(dims) +
                                         " are not valid: every size must be at least 1");
        }
    }
    // Multiply step by step and stop as soon as the limit is passed, so that a header claiming
    // 2^40 x 2^40 x 2^40 voxels cannot overflow the product into something small.
    const auto limit = static_cast<int64_t>(kMaxVoxels);
    int64_t product = 1;
    for (int64_t d : dims) {
        if (d > limit / product) {
            throw file_error(source, "dims " + dims_text(dims) + " claim more than " +
                                         std::to_string(kMaxVoxels) +
                                         " voxels, the most voltex reads");
        }
        product *= d;
    }
}

std::vector<float>& Volume::f32() {
    if (auto* f = std::get_if<std::vector<float>>(&samples)) return *f;
    throw Error(std::string("internal: f32 samples asked of a ") + voxel_type_name(type()) + " volume");
}

void allocate_samples(Volume& v, VoxelType type, WorkerPool* pool) {
    switch (type) {
        case VoxelType::U8: v.samples = std::vector<uint8_t>(); break;
        case VoxelType::I8: v.samples = std::vector<int8_t>(); break;
        case VoxelType::U16: v.samples = std::vector<uint16_t>(); break;
        case VoxelType::I16: v.samples = std::vector<int16_t>(); break;
        case VoxelType::F32: v.samples = std::vector<float>(); break;
    }
    std::visit([&](auto& s) { resize_huge(s, v.voxel_count(), pool); }, v.samples);
}

float representable(float x, VoxelType type) {
    switch (type) {
        case VoxelType::U8: return std::round(std::clamp(x, 0.0f, 255.0f));
        case VoxelType::I8: return std::round(std::clamp(x, -128.0f, 127.0f));
        case VoxelType::I16: return std::round(std::clamp(x, -32768.0f, 32767.0f));
        case VoxelType::U16: return std::round(std::clamp(x, 0.0f, 65535.0f));
        case VoxelType::F32: return x;
    }
    return x;
}

Volume volume_of(std::array<uint32_t, 3> dims, VoxelType type, std::span<const float> values) {
    Volume v;
    v.dims = dims;
    if (values.size() != v.voxel_count())
        throw Error("internal: volume_of got " + std::to_string(values.size()) + " values for dims " + dims_text(dims));
    allocate_samples(v, type);
    std::visit(
        [&](auto& s) {
            using T = typename std::decay_t<decltype(s)>::value_type;
            for (std::size_t i = 0; i < s.size(); ++i) s[i] = T(representable(values[i], type));
        },
        v.samples);
    return v;
}

std::vector<float> values_of(const Volume& v) {
    std::vector<float> out(v.sample_count());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = v.value(i);
    return out;
}

ValueRange value_range(const Volume& v) {
    // The extremes of the stored samples, then the rescale (which may flip them).
    return std::visit(
        [&](const auto& s) -> ValueRange {
            using T = typename std::decay_t<decltype(s)>::value_type;
            bool any = false;
            T lo{}, hi{};
            if constexpr (std::is_floating_point_v<T>) {
                for (T x : s) {
                    if (!std::isfinite(x)) continue;
                    if (!any) lo = hi = x, any = true;
                    else if (x < lo) lo = x;
                    else if (x > hi) hi = x;
                }
            } else if (!s.empty()) {
                // Branch-free, so the compiler vectorises it: a pass over the MRI brain took
                // 30 ms with the branches above.
                lo = hi = s[0], any = true;
                for (T x : s) lo = std::min(lo, x), hi = std::max(hi, x);
            }
            if (!any) return {};  // no finite values at all
            float a = v.rescaled(double(lo)), b = v.rescaled(double(hi));
            return {std::min(a, b), std::max(a, b)};
        },
        v.samples);
}

void check_finite_values(const Volume& v) {
    if (!std::isfinite(v.rescale.slope) || !std::isfinite(v.rescale.intercept) || v.rescale.slope == 0)
        throw file_error(v.source, "rescale slope " + std::to_string(v.rescale.slope) + " and intercept " +
                                       std::to_string(v.rescale.intercept) + " must be finite, the slope not 0");
    // Integer samples are finite: only a rescale can take them past float's range, and then
    // their extremes show it.
    if (v.type() != VoxelType::F32) {
        if (v.rescale.identity()) return;
        const ValueRange r = value_range(v);
        if (std::isfinite(r.min) && std::isfinite(r.max)) return;
    }
    std::size_t bad = 0;
    for_each_value(v, [&](float x) { bad += !std::isfinite(x); });
    if (bad > 0) {
        throw file_error(v.source, std::to_string(bad) + " voxels are NaN or Inf" +
                                       (v.rescale.identity() ? std::string()
                                                             : " after the rescale (slope " +
                                                                   std::to_string(v.rescale.slope) + ")") +
                                       "; voltex needs finite values");
    }
}

}  // namespace voltex

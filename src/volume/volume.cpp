// Volume basics: type names and sizes, the size checks every reader runs before allocating,
// and the finite-value rule every reader enforces after decoding.
#include "volume/volume.h"

#include <cmath>
#include <limits>

#include "util/error.h"

namespace voltex {

const char* voxel_type_name(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return "u8";
        case VoxelType::I16: return "i16";
        case VoxelType::U16: return "u16";
        case VoxelType::F32: return "f32";
    }
    return "?";
}

std::size_t voxel_type_size(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return 1;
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

ValueRange value_range(const Volume& v) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -std::numeric_limits<float>::infinity();
    for (float x : v.values) {
        if (!std::isfinite(x)) continue;
        if (x < lo) lo = x;
        if (x > hi) hi = x;
    }
    if (lo > hi) return {};  // no finite values at all
    return {lo, hi};
}

void check_finite_values(const Volume& v) {
    std::size_t bad = 0;
    for (float x : v.values) {
        if (!std::isfinite(x)) ++bad;
    }
    if (bad > 0) {
        throw file_error(v.source, std::to_string(bad) +
                                       " voxels are NaN or Inf; voltex needs finite values");
    }
}

}  // namespace voltex

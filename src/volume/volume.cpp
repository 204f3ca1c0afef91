// Volume basics: type names and sizes, the size checks every reader runs before allocating,
// and the finite-value rule every reader enforces after decoding.
#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "util/error.h"
#include "util/huge_pages.h"
#include "util/worker_pool.h"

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
        case VoxelType::U8: return representable_as<uint8_t>(x);
        case VoxelType::I8: return representable_as<int8_t>(x);
        case VoxelType::I16: return representable_as<int16_t>(x);
        case VoxelType::U16: return representable_as<uint16_t>(x);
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

namespace {

// The smallest and largest of n integer samples, folded into lo and hi. Out of the scan's
// lambdas, where GCC 12 did not vectorise the same loop ("control flow in loop"): a range of
// the MRI brain took 31.6 ms on one thread there.
template <typename T>
void fold_extremes(const T* p, std::size_t n, T& lo, T& hi) {
    T l = lo, h = hi;
    for (std::size_t i = 0; i < n; ++i) {
        const T x = p[i];
        l = x < l ? x : l;
        h = x > h ? x : h;
    }
    lo = l, hi = h;
}

}  // namespace

std::optional<ValueRange> stored_range(const Volume& v, const Region& r, WorkerPool* pool) {
    // Rows in chunks of 64, each chunk's extremes in its own slot: the same result whatever
    // the thread count.
    constexpr std::size_t kRows = 64;
    const std::size_t rows = std::size_t(r.dims[1]) * r.dims[2];
    if (rows == 0 || r.dims[0] == 0) return std::nullopt;
    std::vector<std::pair<float, float>> part((rows + kRows - 1) / kRows,
                                              {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()});
    // Extremes of the stored samples, rescaled at the end (a negative slope swaps them).
    std::visit(
        [&](const auto& samples) {
            using T = typename std::decay_t<decltype(samples)>::value_type;
            auto scan = [&](std::size_t begin, std::size_t end) {
                auto row_start = [&](std::size_t row) {
                    const std::size_t y = row % r.dims[1], z = row / r.dims[1];
                    return &samples[((r.origin[2] + z) * v.dims[1] + r.origin[1] + y) * v.dims[0] + r.origin[0]];
                };
                for (std::size_t c = begin / kRows; c * kRows < end; ++c) {
                    float lo = part[c].first, hi = part[c].second;
                    const std::size_t last = std::min(end, (c + 1) * kRows);
                    for (std::size_t row = std::max(begin, c * kRows); row < last; ++row) {
                        const T* p = row_start(row);
                        if constexpr (std::is_integral_v<T>) {
                            // Integers are finite: extremes in the stored type. Rows that
                            // follow each other in memory (a region as wide as the volume)
                            // are one run.
                            std::size_t n = r.dims[0];
                            while (row + 1 < last && row_start(row + 1) == p + n) n += r.dims[0], ++row;
                            T l = p[0], h = p[0];
                            fold_extremes(p, n, l, h);
                            lo = std::min(lo, float(l)), hi = std::max(hi, float(h));
                        } else {
                            for (uint32_t x = 0; x < r.dims[0]; ++x) {
                                if (!std::isfinite(p[x])) continue;
                                lo = std::min(lo, p[x]), hi = std::max(hi, p[x]);
                            }
                        }
                    }
                    part[c] = {lo, hi};
                }
            };
            if (pool) pool->parallel_for(rows, kRows, scan);
            else scan(0, rows);
        },
        v.samples);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (const auto& [a, b] : part) lo = std::min(lo, a), hi = std::max(hi, b);
    if (lo > hi) return std::nullopt;
    return ValueRange{lo, hi};
}

ValueRange region_range(const Volume& v, const Region& r, WorkerPool* pool) {
    const std::optional<ValueRange> stored = stored_range(v, r, pool);
    if (!stored) return {};
    const float a = v.rescaled(stored->min), b = v.rescaled(stored->max);
    return {std::min(a, b), std::max(a, b)};
}

ValueRange value_range(const Volume& v, WorkerPool* pool) {
    return region_range(v, Region{{0, 0, 0}, v.dims}, pool);
}

void check_finite_values(const Volume& v, WorkerPool* pool) {
    if (!std::isfinite(v.rescale.slope) || !std::isfinite(v.rescale.intercept) || v.rescale.slope == 0)
        throw file_error(v.source, "rescale slope " + std::to_string(v.rescale.slope) + " and intercept " +
                                       std::to_string(v.rescale.intercept) + " must be finite, the slope not 0");
    // Integer samples are finite: only a rescale can take them past float's range. The
    // rescale is affine, so where the ends of the stored type stay finite every sample does,
    // and nothing is read; otherwise the volume's own extremes decide.
    if (v.type() != VoxelType::F32) {
        if (v.rescale.identity()) return;
        const bool type_fits = std::visit(
            [&](const auto& s) {
                using T = typename std::decay_t<decltype(s)>::value_type;
                if constexpr (std::is_integral_v<T>)
                    return std::isfinite(v.rescale.value_of(double(std::numeric_limits<T>::lowest()))) &&
                           std::isfinite(v.rescale.value_of(double(std::numeric_limits<T>::max())));
                return false;
            },
            v.samples);
        if (type_fits) return;
        const ValueRange r = value_range(v, pool);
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

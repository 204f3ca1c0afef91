#include "classify/scalar_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <variant>

#include "util/huge_pages.h"
#include "util/rounding.h"

namespace voltex {
namespace {

uint16_t quantise(double t) { return uint16_t(round_half_away(std::clamp(t, 0.0, 1.0) * 65535.0)); }

}  // namespace

namespace {

// The region's scalars as levels over the window into `dst` (x fastest), each level through
// `out` (the 16-bit level itself, or its 8-bit texel).
template <typename Out, typename Convert>
void quantise_into(const Volume& v, const Region& r, const ScalarWindow& w, WorkerPool& pool, Out* dst_all,
                   Convert out) {
    const double scale = 1.0 / w.width();
    auto level = [&](double stored) { return out(quantise((double(v.rescaled(stored)) - w.lo) * scale)); };
    const std::size_t count = std::size_t(r.dims[0]) * r.dims[1] * r.dims[2];
    std::visit(
        [&](const auto& samples) {
            using T = typename std::decay_t<decltype(samples)>::value_type;
            // 8- and 16-bit samples: an exact table of every stored value's level, where the
            // region is large enough to pay for it (small bricks compute each level).
            std::vector<Out> lut;
            const bool table = std::is_integral_v<T> && count >= (std::size_t(4) << (8 * sizeof(T)));
            if (table) {
                // On the pool: 16-bit tables are a millisecond each, once per brick and slab.
                lut.resize(std::size_t(1) << (8 * sizeof(T)));
                pool.parallel_for(lut.size(), 4096, [&](std::size_t b, std::size_t e) {
                    for (std::size_t k = b; k < e; ++k) lut[k] = level(double(T(k)));
                });
            }
            pool.parallel_for(std::size_t(r.dims[1]) * r.dims[2], 64, [&](std::size_t begin, std::size_t end) {
                // In locals: a byte store may alias anything reached through the captures, so
                // the loop would reload the table's address and the row length per texel
                // (that reload was 70% of this loop's time on 16-bit CT).
                const Out* const levels = lut.data();
                const uint32_t width = r.dims[0];
                for (std::size_t row = begin; row < end; ++row) {
                    const uint32_t y = uint32_t(row % r.dims[1]), z = uint32_t(row / r.dims[1]);
                    const T* src = &samples[(std::size_t(r.origin[2] + z) * v.dims[1] + r.origin[1] + y) * v.dims[0] +
                                            r.origin[0]];
                    Out* dst = dst_all + row * width;
                    if constexpr (std::is_integral_v<T>)
                        if (table) {
                            for (uint32_t x = 0; x < width; ++x) dst[x] = levels[std::make_unsigned_t<T>(src[x])];
                            continue;
                        }
                    for (uint32_t x = 0; x < width; ++x) dst[x] = level(double(src[x]));
                }
            });
        },
        v.samples);
}

}  // namespace

ScalarTexels quantise_region(const Volume& v, const Region& r, const ScalarWindow& w, WorkerPool& pool) {
    ScalarTexels t;
    t.dims = r.dims;
    resize_huge(t.values, t.voxel_count());
    quantise_into(v, r, w, pool, t.values.data(), [](uint16_t level) { return level; });
    return t;
}

void quantise_region_8bit(const Volume& v, const Region& r, const ScalarWindow& w, WorkerPool& pool, uint8_t* out) {
    quantise_into(v, r, w, pool, out, [](uint16_t level) { return to_unorm8(level); });
}

double range_width(ValueRange range) {
    const double w = double(range.max) - double(range.min);
    return w > 0 ? w : 1.0;
}

glm::dvec3 shading_gradient(const Volume& v, double unit, uint32_t x, uint32_t y, uint32_t z) {
    const uint32_t p[3] = {x, y, z};
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) {
        uint32_t lo[3] = {x, y, z}, hi[3] = {x, y, z};
        lo[a] = p[a] > 0 ? p[a] - 1 : 0;
        hi[a] = std::min(p[a] + 1, v.dims[a] - 1);
        g[a] = (double(v.at(hi[0], hi[1], hi[2])) - double(v.at(lo[0], lo[1], lo[2]))) / (2.0 * unit);
    }
    return g;
}

double gradient_scale(const Volume& v, ValueRange range) {
    const double unit = range_width(range);
    // Every voxel of a sparse lattice (about 2^18 of them) is enough for a percentile.
    const std::size_t n = v.voxel_count();
    const std::size_t stride = std::max<std::size_t>(1, n >> 18) | 1;  // odd: no aliasing with rows
    std::vector<double> lengths;
    for (std::size_t i = 0; i < n; i += stride) {
        const uint32_t x = uint32_t(i % v.dims[0]), y = uint32_t(i / v.dims[0] % v.dims[1]);
        const uint32_t z = uint32_t(i / (std::size_t(v.dims[0]) * v.dims[1]));
        const double len = glm::length(shading_gradient(v, unit, x, y, z));
        if (len > 0.05 * kFullShadeGradient) lengths.push_back(len);
    }
    if (lengths.empty()) return kFullShadeGradient;
    auto p90 = lengths.begin() + std::ptrdiff_t(0.9 * double(lengths.size() - 1));
    std::nth_element(lengths.begin(), p90, lengths.end());
    return std::max(kFullShadeGradient, *p90);
}

RgbaVolume gradient_texels(const Volume& v, const Region& r, const ScalarWindow& w, ValueRange range,
                           double scale, WorkerPool& pool) {
    const double unit = range_width(range);
    RgbaVolume t;
    t.dims = r.dims;
    t.rgba.resize(4 * t.voxel_count());
    std::visit(
        [&](const auto& samples) {
            // shading_gradient's arithmetic on the typed samples, the row's neighbours found
            // once a row instead of per value through the variant: the same doubles, so the
            // same bytes.
            pool.parallel_for(std::size_t(r.dims[1]) * r.dims[2], 16, [&](std::size_t begin, std::size_t end) {
                // In locals: byte stores may alias what the captures reach.
                const auto* const s = samples.data();
                const Rescale rescale = v.rescale;
                const uint32_t W = v.dims[0], H = v.dims[1], D = v.dims[2], width = r.dims[0], x_origin = r.origin[0];
                const std::size_t plane = std::size_t(W) * H;
                const double twice_unit = 2.0 * unit, gradient_unit = scale;
                auto value = [&](std::size_t i) { return double(rescale.value_of(double(s[i]))); };
                for (std::size_t row = begin; row < end; ++row) {
                    const uint32_t vy = r.origin[1] + uint32_t(row % r.dims[1]), vz = r.origin[2] + uint32_t(row / r.dims[1]);
                    const std::size_t at_row = std::size_t(vz) * plane + std::size_t(vy) * W;
                    const std::size_t y_lo = std::size_t(vz) * plane + std::size_t(vy > 0 ? vy - 1 : 0) * W;
                    const std::size_t y_hi = std::size_t(vz) * plane + std::size_t(std::min(vy + 1, H - 1)) * W;
                    const std::size_t z_lo = std::size_t(vz > 0 ? vz - 1 : 0) * plane + std::size_t(vy) * W;
                    const std::size_t z_hi = std::size_t(std::min(vz + 1, D - 1)) * plane + std::size_t(vy) * W;
                    uint8_t* dst = &t.rgba[4 * row * width];
                    for (uint32_t x = 0; x < width; ++x, dst += 4) {
                        const uint32_t vx = x_origin + x;
                        const uint32_t x_lo = vx > 0 ? vx - 1 : 0, x_hi = std::min(vx + 1, W - 1);
                        glm::dvec3 g((value(at_row + x_hi) - value(at_row + x_lo)) / twice_unit,
                                     (value(y_hi + vx) - value(y_lo + vx)) / twice_unit,
                                     (value(z_hi + vx) - value(z_lo + vx)) / twice_unit);
                        g /= gradient_unit;
                        const double len = glm::length(g);
                        if (len > 1) g /= len;  // within [-1, 1] per component, direction kept
                        for (int c = 0; c < 3; ++c)
                            dst[c] = uint8_t(std::clamp<int64_t>(round_half_away(kGradientZero[c] + 127.0 * g[c]), 0, 255));
                        dst[3] = to_unorm8(quantise(w.to_unit(value(at_row + vx))));
                    }
                }
            });
        },
        v.samples);
    return t;
}

}  // namespace voltex

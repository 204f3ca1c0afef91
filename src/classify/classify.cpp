#include "classify/classify.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <variant>

#include "classify/straight_colour_kernels.h"
#include "util/huge_pages.h"

namespace voltex {
namespace {

uint8_t to_byte(float v) {
    return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

// The TF's coordinate of a value: the value itself, or its place in the range.
float tf_coordinate(const TransferFunction& tf, float value, ValueRange range) {
    if (tf.space != TransferFunction::Space::Normalized) return value;
    const float span = range.max - range.min;
    if (!std::isfinite(span))  // a range wider than FLT_MAX (e.g. -FLT_MAX..FLT_MAX): inf / inf would be NaN
        return float((double(value) - range.min) / (double(range.max) - range.min));
    return span > 0 ? (value - range.min) / span : 0.0f;
}

// Colour times the opacity as stored (the byte), so that rgb / a is the TF's colour: with
// the unrounded opacity, skin at opacity 2.6/255 (stored 3) kept colour bytes of 2.6 x
// its colour, a hue off by up to a fifth where opacity is a few levels. rgb <= a holds.
std::array<uint8_t, 4> premultiplied_bytes(Rgba c) {
    const float a = std::round(std::clamp(c.a, 0.0f, 1.0f) * 255.0f) / 255.0f;
    return {to_byte(c.r * a), to_byte(c.g * a), to_byte(c.b * a), to_byte(c.a)};
}

}  // namespace

ValueRange normalization_range(const Volume& v) { return value_range(v); }

std::array<uint8_t, 4> classify_value(const TransferFunction& tf, float value, ValueRange range) {
    return premultiplied_bytes(evaluate(tf, tf_coordinate(tf, value, range)));
}

namespace {

// The value of each voxel of region `r` through an exact LUT over the region's stored values
// for integer samples (one TF evaluation per distinct stored value, at most 65,536; built where
// the region has at least four voxels an entry), the TF for the rest; `range` is what a
// normalized TF spans (the whole volume's), `entry` turns a TF sample (straight colour) into
// the stored bytes. The same bytes for a voxel whatever region it is classified in.
// `out` keeps its storage where it is large enough: fresh pages cost a slab more than its
// classification on a VM.
template <typename Entry>
void classify_into(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range, WorkerPool& pool,
                   Entry entry, RgbaVolume& out) {
    out.dims = r.dims;
    resize_huge(out.rgba, 4 * out.voxel_count());
    auto at = [&](float value) { return entry(evaluate(tf, tf_coordinate(tf, value, range))); };
    const std::size_t rows = std::size_t(r.dims[1]) * r.dims[2];
    std::visit(
        [&](const auto& samples) {
            using T = typename std::decay_t<decltype(samples)>::value_type;
            auto row_of = [&](std::size_t row) {
                return &samples[(std::size_t(r.origin[2] + row / r.dims[1]) * v.dims[1] + r.origin[1] +
                                 row % r.dims[1]) * v.dims[0] + r.origin[0]];
            };
            std::vector<std::array<uint8_t, 4>> lut;
            int lo = 0;
            if constexpr (std::is_integral_v<T>) {
                // The stored extremes by the volume's vectorised scan on the pool (a plain loop
                // here was a serial tenth of classifying straight colour on two threads).
                const std::optional<ValueRange> stored = stored_range(v, r, &pool);
                lo = stored ? int(stored->min) : 0;
                const int hi = stored ? int(stored->max) : 0;
                if (std::size_t(hi - lo + 1) * 4 <= out.voxel_count()) {
                    lut.resize(std::size_t(hi - lo) + 1);
                    for (std::size_t i = 0; i < lut.size(); ++i) lut[i] = at(v.rescaled(double(lo + int(i))));
                }
            }
            auto classify_rows = [&](std::size_t begin, std::size_t end) {
                // In locals: a byte store may alias what the captures reach, and the loop
                // would reload the table, its base and the row length per texel.
                const std::array<uint8_t, 4>* const table = lut.empty() ? nullptr : lut.data();
                const int base = lo;
                const uint32_t width = r.dims[0];
                for (std::size_t row = begin; row < end; ++row) {
                    const T* src = row_of(row);
                    uint8_t* dst = out.rgba.data() + 4 * row * width;
                    if (table) {
                        for (uint32_t x = 0; x < width; ++x) std::memcpy(dst + 4 * x, &table[int(src[x]) - base], 4);
                        continue;
                    }
                    for (uint32_t x = 0; x < width; ++x, dst += 4) {
                        const std::array<uint8_t, 4> c = at(v.rescaled(double(src[x])));
                        std::memcpy(dst, c.data(), 4);
                    }
                }
            };
            const std::size_t rows_per_chunk = std::max<std::size_t>(1, (std::size_t(1) << 16) / std::max(1u, r.dims[0]));
            pool.parallel_for(rows, rows_per_chunk, classify_rows);
        },
        v.samples);
}

template <typename Entry>
RgbaVolume classify_with(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                         WorkerPool& pool, Entry entry) {
    RgbaVolume out;
    classify_into(v, r, tf, range, pool, entry, out);
    return out;
}

Region whole_of(const Volume& v) { return {{0, 0, 0}, v.dims}; }

}  // namespace

namespace {

// The colour of a voxel that is transparent with nothing visible near is never seen: it is
// the encoder's to choose. In a 4x4 tile of a slice (a BC3 block of a volume encoded whole)
// that holds seen voxels too, such voxels take the tile's mean seen colour, so that they pull
// no endpoint away from the colours that are shown (zeros among straight colours cost fast's
// box fit 3 dB on the MRI brain); tiles with nothing seen stay zero, all-zero blocks the
// encoders pass over.
void fill_unseen_colour(RgbaVolume& out, const std::vector<uint8_t>& unseen, WorkerPool& pool) {
    const uint32_t w = out.dims[0], h = out.dims[1], d = out.dims[2];
    const uint32_t tiles_y = (h + 3) / 4;
    pool.parallel_for(std::size_t(tiles_y) * d, 16, [&](std::size_t begin, std::size_t end) {
        const uint8_t* const flags = unseen.data();
        for (std::size_t row = begin; row < end; ++row) {
            const uint32_t z = uint32_t(row / tiles_y), y0 = 4 * uint32_t(row % tiles_y);
            const uint32_t y1 = std::min(y0 + 4, h);
            for (uint32_t x0 = 0; x0 < w; x0 += 4) {
                const uint32_t x1 = std::min(x0 + 4, w);
                if (x1 == x0 + 4 && y1 == y0 + 4) {
                    // A whole tile all unseen (empty space) or all seen has nothing to fill:
                    // its flags, four rows of four bytes, decide without a texel's sums.
                    uint32_t any = 0, all = ~0u;
                    for (uint32_t y = y0; y < y1; ++y) {
                        uint32_t f;
                        std::memcpy(&f, flags + (std::size_t(z) * h + y) * w + x0, 4);
                        any |= f, all &= f;
                    }
                    if (any == 0 || all == 0x01010101u) continue;
                }
                uint32_t sum[3] = {0, 0, 0}, seen = 0, hidden = 0;
                for (uint32_t y = y0; y < y1; ++y)
                    for (uint32_t x = x0; x < x1; ++x) {
                        const std::size_t i = (std::size_t(z) * h + y) * w + x;
                        if (unseen[i]) {
                            ++hidden;
                            continue;
                        }
                        for (int c = 0; c < 3; ++c) sum[c] += out.rgba[4 * i + c];
                        ++seen;
                    }
                if (!seen || !hidden) continue;
                for (uint32_t y = y0; y < y1; ++y)
                    for (uint32_t x = x0; x < x1; ++x) {
                        const std::size_t i = (std::size_t(z) * h + y) * w + x;
                        if (unseen[i])
                            for (int c = 0; c < 3; ++c) out.rgba[4 * i + c] = uint8_t((sum[c] + seen / 2) / seen);
                    }
            }
        }
    });
}

}  // namespace

const RgbaVolume& classify_straight_region(const Volume& v, const Region& r, const TransferFunction& tf,
                                           ValueRange range, WorkerPool& pool, StraightScratch& scratch) {
    // The texels of `r` depend on a wider box: the 3x3x3 neighbourhood (one voxel around, within
    // the volume) and the 4x4 tiles of the unseen-colour fill, which lie on the volume's grid.
    // So the work is done over `tiles` (r widened to whole tiles in x and y) from classified
    // texels of `apron` (tiles and one voxel more), and r is cut out of it.
    Region tiles = r, apron;
    for (int a = 0; a < 2; ++a) {
        const uint32_t lo = r.origin[a] / 4 * 4, hi = std::min((r.origin[a] + r.dims[a] + 3) / 4 * 4, v.dims[a]);
        tiles.origin[a] = lo, tiles.dims[a] = hi - lo;
    }
    for (int a = 0; a < 3; ++a) {
        const uint32_t lo = tiles.origin[a] > 0 ? tiles.origin[a] - 1 : 0;
        const uint32_t hi = std::min(tiles.origin[a] + tiles.dims[a] + 1, v.dims[a]);
        apron.origin[a] = lo, apron.dims[a] = hi - lo;
    }
    classify_into(v, apron, tf, range, pool, [](Rgba c) {
        return std::array<uint8_t, 4>{to_byte(c.r), to_byte(c.g), to_byte(c.b), to_byte(c.a)};
    }, scratch.exact);
    const RgbaVolume& exact = scratch.exact;
    // The GPU filters colour and opacity apart and multiplies them, where the truth filters
    // their product: between skin at opacity 3/255 and bone at 200/255 the filtered straight
    // colour is half skin's, the truth's almost all bone's. So each voxel stores the
    // opacity-weighted mean colour of its 3x3x3 neighbourhood, its own colour weighted
    // straight::kSelfWeight times a neighbour's: a voxel much fainter than its neighbours takes their
    // colour (and a transparent one, weight 0, takes it wholly), a voxel among peers of its
    // opacity keeps its own. Measured on the CT head (rgba8 straight against the classification
    // in double precision, CPU reference): ct-bone 36.5 -> 48.7 dB, grayscale 45.8 -> 51.0,
    // ct-soft-tissue 34.1 -> 43.8; the weight peaks between 48 and 64 on all three.
    RgbaVolume& out = scratch.tiles;
    out.dims = tiles.dims;
    resize_huge(out.rgba, 4 * out.voxel_count());
    std::vector<uint8_t>& unseen = scratch.unseen;  // transparent with nothing visible near
    resize_huge(unseen, out.voxel_count());  // every entry written below
    const uint32_t w = tiles.dims[0], h = tiles.dims[1], aw = apron.dims[0];
    const int H = int(v.dims[1]), D = int(v.dims[2]);
    // The 3x3x3 sums are a box filter plus the extra self weight: per output row, the nine
    // neighbour rows' colour x opacity and opacity added column by column, then three columns
    // a texel (straight_row). Neighbours outside the volume count nothing, as the apron holds
    // every voxel inside it. The same integers as summing the 27 neighbours one by one, so
    // the same bytes. Only the columns within one of the extent of the nine rows' opacity are
    // summed: the rest have weight 0 (transparent, nothing visible near), which empty space
    // around a CT or MRI makes most of a slab.
    const std::size_t apron_rows = std::size_t(apron.dims[1]) * apron.dims[2];
    std::vector<int32_t>& extents = scratch.extents;
    resize_huge(extents, 2 * apron_rows);
    pool.parallel_for(apron_rows, 64, [&](std::size_t begin, std::size_t end) {
        for (std::size_t row = begin; row < end; ++row) {
            const uint8_t* t = exact.rgba.data() + 4 * row * aw;
            int32_t first = 0, last = int32_t(aw) - 1;
            while (first <= last && t[4 * first + 3] == 0) ++first;
            while (last >= first && t[4 * last + 3] == 0) --last;
            extents[2 * row] = first <= last ? first : -1;
            extents[2 * row + 1] = first <= last ? last : -1;
        }
    });
    pool.parallel_for(std::size_t(h) * tiles.dims[2], 16, [&](std::size_t begin, std::size_t end) {
        std::vector<uint32_t> columns(4 * (std::size_t(aw) + 2));  // a zero column each side
        uint32_t* const inner = columns.data() + 4;
        const int first_xa = int(tiles.origin[0] - apron.origin[0]);
        for (std::size_t row = begin; row < end; ++row) {
            const uint32_t ty = uint32_t(row % h), tz = uint32_t(row / h);
            const int y = int(tiles.origin[1] + ty), z = int(tiles.origin[2] + tz);  // in the volume
            const std::size_t k = (std::size_t(tz) * h + ty) * w;
            int lo = int(aw), hi = -1;  // opacity's columns in the nine rows
            for (int nz = std::max(z - 1, 0); nz <= std::min(z + 1, D - 1); ++nz)
                for (int ny = std::max(y - 1, 0); ny <= std::min(y + 1, H - 1); ++ny) {
                    const std::size_t a = std::size_t(nz - int(apron.origin[2])) * apron.dims[1] + std::size_t(ny - int(apron.origin[1]));
                    if (extents[2 * a] < 0) continue;
                    lo = std::min(lo, extents[2 * a]), hi = std::max(hi, extents[2 * a + 1]);
                }
            // Output texels [t0, t1) see opacity; the rest of the row is zero and unseen.
            const int t0 = std::clamp(lo - 1 - first_xa, 0, int(w)), t1 = std::clamp(hi + 2 - first_xa, 0, int(w));
            if (t0 >= t1) {
                std::memset(&out.rgba[4 * k], 0, 4 * std::size_t(w));
                std::memset(&unseen[k], 1, w);
                continue;
            }
            std::memset(&out.rgba[4 * k], 0, 4 * std::size_t(t0));
            std::memset(&unseen[k], 1, std::size_t(t0));
            std::memset(&out.rgba[4 * (k + std::size_t(t1))], 0, 4 * std::size_t(int(w) - t1));
            std::memset(&unseen[k + std::size_t(t1)], 1, std::size_t(int(w) - t1));
            // Texels [t0, t1) read columns [t0 - 1, t1] (apron coordinates shifted by
            // first_xa): zero them, then sum the nine rows over the opacity's columns.
            const int c0 = std::max(first_xa + t0 - 1, -1), c1 = std::min(first_xa + t1, int(aw));
            std::fill(inner + 4 * c0, inner + 4 * (c1 + 1), 0u);
            for (int nz = std::max(z - 1, 0); nz <= std::min(z + 1, D - 1); ++nz)
                for (int ny = std::max(y - 1, 0); ny <= std::min(y + 1, H - 1); ++ny)
                    straight::add_weighted_row(exact.texel(uint32_t(lo), uint32_t(ny) - apron.origin[1], uint32_t(nz) - apron.origin[2]),
                                     uint32_t(hi - lo + 1), inner + 4 * lo);
            straight::straight_row(columns.data(), exact.texel(0, uint32_t(y) - apron.origin[1], uint32_t(z) - apron.origin[2]),
                         uint32_t(first_xa + t0), uint32_t(t1 - t0), &out.rgba[4 * (k + std::size_t(t0))],
                         &unseen[k + std::size_t(t0)]);
        }
    });
    fill_unseen_colour(out, unseen, pool);
    if (tiles.origin == r.origin && tiles.dims == r.dims) return out;
    cut_box_into(out, {r.origin[0] - tiles.origin[0], r.origin[1] - tiles.origin[1], 0}, r.dims, scratch.cut);
    return scratch.cut;
}

RgbaVolume classify_straight_region(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                                    WorkerPool& pool) {
    StraightScratch scratch;
    const RgbaVolume& out = classify_straight_region(v, r, tf, range, pool, scratch);
    return &out == &scratch.tiles ? std::move(scratch.tiles) : std::move(scratch.cut);
}

RgbaVolume classify_straight(const Volume& v, const TransferFunction& tf, WorkerPool& pool) {
    check_finite_values(v, &pool);
    return classify_straight_region(v, whole_of(v), tf, normalization_range(v), pool);
}

RgbaVolume classify_region(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                           WorkerPool& pool) {
    return classify_with(v, r, tf, range, pool, premultiplied_bytes);
}

void classify_region_into(const Volume& v, const Region& r, const TransferFunction& tf, ValueRange range,
                          WorkerPool& pool, RgbaVolume& out) {
    classify_into(v, r, tf, range, pool, premultiplied_bytes, out);
}

RgbaVolume premultiply(const RgbaVolume& straight) {
    RgbaVolume out = straight;
    for (std::size_t i = 0; i < out.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c)
            out.rgba[i + c] = uint8_t((uint32_t(out.rgba[i + c]) * out.rgba[i + 3] + 127) / 255);
    return out;
}

RgbaVolume unpremultiply(const RgbaVolume& premultiplied) {
    RgbaVolume out = premultiplied;
    for (std::size_t i = 0; i < out.rgba.size(); i += 4) {
        const uint32_t a = out.rgba[i + 3];
        for (int c = 0; c < 3; ++c)
            out.rgba[i + c] = a ? uint8_t(std::min<uint32_t>(255, (uint32_t(out.rgba[i + c]) * 255 + a / 2) / a)) : 0;
    }
    return out;
}

RgbaVolume classify(const Volume& v, const TransferFunction& tf, WorkerPool& pool) {
    check_finite_values(v, &pool);
    return classify_with(v, whole_of(v), tf, normalization_range(v), pool, premultiplied_bytes);
}

}  // namespace voltex

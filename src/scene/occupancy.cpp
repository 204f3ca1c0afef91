#include "scene/occupancy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "classify/classify.h"
#include "scene/slab_encoding.h"
#include "util/error.h"
#include "util/huge_pages.h"

namespace voltex {
namespace {

std::array<uint32_t, 3> block_count(const std::array<uint32_t, 3>& dims) {
    return {(dims[0] + kOccupancyBlock - 1) / kOccupancyBlock, (dims[1] + kOccupancyBlock - 1) / kOccupancyBlock,
            (dims[2] + kOccupancyBlock - 1) / kOccupancyBlock};
}

// Runs `block_fn(bx, by, bz, x0, x1, y0, y1, z0, z1)` for every block, z-slabs of blocks in
// parallel (each slab writes only its own blocks).
template <class Fn>
void for_each_block(const OccupancySummary& s, WorkerPool& pool, Fn block_fn) {
    pool.parallel_for(s.blocks[2], 1, [&](std::size_t b0, std::size_t b1) {
        for (std::size_t bz = b0; bz < b1; ++bz)
            for (uint32_t by = 0; by < s.blocks[1]; ++by)
                for (uint32_t bx = 0; bx < s.blocks[0]; ++bx) {
                    const uint32_t x0 = bx * kOccupancyBlock, y0 = by * kOccupancyBlock,
                                   z0 = uint32_t(bz) * kOccupancyBlock;
                    block_fn((std::size_t(bz) * s.blocks[1] + by) * s.blocks[0] + bx, x0,
                             std::min(x0 + kOccupancyBlock, s.dims[0]), y0, std::min(y0 + kOccupancyBlock, s.dims[1]),
                             z0, std::min(z0 + kOccupancyBlock, s.dims[2]));
                }
    });
}

// Folds one row into running per-column extremes. Kept out of the lambdas that call it, so
// that GCC vectorises it (it did not vectorise the per-block loops it replaces: 33 ms for the
// MRI brain's summary on one thread).
template <typename T>
void fold_row(const T* __restrict row, std::size_t n, T* __restrict lo, T* __restrict hi) {
    for (std::size_t i = 0; i < n; ++i) {
        const T x = row[i];
        lo[i] = x < lo[i] ? x : lo[i];
        hi[i] = x > hi[i] ? x : hi[i];
    }
}

}  // namespace

OccupancySummary summarise_alpha(const RgbaVolume& rgba, WorkerPool& pool) {
    OccupancySummary s;
    s.dims = rgba.dims;
    s.blocks = block_count(rgba.dims);
    s.alpha_max.assign(std::size_t(s.blocks[0]) * s.blocks[1] * s.blocks[2], 0);
    for_each_block(s, pool, [&](std::size_t i, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1, uint32_t z0,
                                uint32_t z1) {
        uint8_t m = 0;
        for (uint32_t z = z0; z < z1; ++z)
            for (uint32_t y = y0; y < y1; ++y) {
                const uint8_t* row = rgba.texel(x0, y, z);
                for (uint32_t x = 0; x < x1 - x0; ++x) m = std::max(m, row[4 * x + 3]);
            }
        s.alpha_max[i] = m;
    });
    return s;
}

namespace {

// summarise_classified for integer samples: each stored value's classified opacity from one
// table (the byte classification stores: classify_value), and each block's largest looked up
// in its rows, on the pool, with no classified copy of any slab.
template <typename T>
void summarise_integer_alpha(const Volume& v, const std::vector<T>& samples, const TransferFunction& tf,
                             ValueRange range, WorkerPool& pool, OccupancySummary& s) {
    const std::optional<ValueRange> stored = stored_range(v, Region{{0, 0, 0}, v.dims}, &pool);
    if (!stored) return;
    const int lo = int(stored->min), hi = int(stored->max);
    std::vector<uint8_t> alpha(std::size_t(hi - lo) + 1);
    pool.parallel_for(alpha.size(), 1024, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) alpha[i] = classify_value(tf, float(v.rescaled(double(lo + int(i)))), range)[3];
    });
    // A row of blocks at a time, its sixteen voxel rows in order (sequential reads, not a
    // block's scattered sixteen), each row's four-voxel groups folded into the blocks' maxima.
    // The table and the sizes in locals: byte stores may alias what the captures reach.
    pool.parallel_for(std::size_t(s.blocks[1]) * s.blocks[2], 4, [&](std::size_t begin, std::size_t end) {
        const uint8_t* const table = alpha.data();
        const int base = lo;
        const T* const all = samples.data();
        const uint32_t W = v.dims[0], H = v.dims[1], D = v.dims[2], bw = s.blocks[0], bh = s.blocks[1];
        std::vector<uint8_t> m(bw);
        for (std::size_t row = begin; row < end; ++row) {
            const uint32_t by = uint32_t(row % bh), bz = uint32_t(row / bh);
            std::fill(m.begin(), m.end(), uint8_t(0));
            for (uint32_t z = 4 * bz; z < std::min(4 * bz + 4, D); ++z)
                for (uint32_t y = 4 * by; y < std::min(4 * by + 4, H); ++y) {
                    const T* r = all + (std::size_t(z) * H + y) * W;
                    uint32_t bx = 0;
                    for (; 4 * bx + 4 <= W; ++bx, r += 4) {
                        const uint8_t a = std::max(std::max(table[int(r[0]) - base], table[int(r[1]) - base]),
                                                   std::max(table[int(r[2]) - base], table[int(r[3]) - base]));
                        m[bx] = std::max(m[bx], a);
                    }
                    for (uint32_t x = 4 * bx; x < W; ++x) m[bx] = std::max(m[bx], table[int(all[(std::size_t(z) * H + y) * W + x]) - base]);
                }
            std::copy(m.begin(), m.end(), s.alpha_max.begin() + std::ptrdiff_t(row * bw));
        }
    });
}

}  // namespace

OccupancySummary summarise_classified(const Volume& v, const TransferFunction& tf, ValueRange range,
                                      WorkerPool& pool) {
    OccupancySummary s;
    s.dims = v.dims;
    s.blocks = block_count(v.dims);
    s.alpha_max.assign(std::size_t(s.blocks[0]) * s.blocks[1] * s.blocks[2], 0);
    bool done = false;
    std::visit(
        [&](const auto& samples) {
            using T = typename std::decay_t<decltype(samples)>::value_type;
            if constexpr (std::is_integral_v<T>) {
                summarise_integer_alpha(v, samples, tf, range, pool, s);
                done = true;
            }
        },
        v.samples);
    if (done) return s;
    // Slabs of whole block rows, about 4 Mi voxels each, classified and summarised in turn.
    const std::size_t slice = std::size_t(v.dims[0]) * v.dims[1];
    const uint32_t rows = uint32_t(std::clamp<std::size_t>(kSlabVoxels / std::max<std::size_t>(1, slice) /
                                                               kOccupancyBlock, 1, s.blocks[2]));
    RgbaVolume slab;  // one buffer for every slab
    for (uint32_t bz0 = 0; bz0 < s.blocks[2]; bz0 += rows) {
        const uint32_t z0 = bz0 * kOccupancyBlock, z1 = std::min((bz0 + rows) * kOccupancyBlock, v.dims[2]);
        classify_region_into(v, {{0, 0, z0}, {v.dims[0], v.dims[1], z1 - z0}}, tf, range, pool, slab);
        // Block rows on the pool: each writes only its own blocks' maxima.
        const uint32_t slab_blocks_z = (z1 - z0 + kOccupancyBlock - 1) / kOccupancyBlock;
        pool.parallel_for(std::size_t(slab_blocks_z) * s.blocks[1], 8, [&](std::size_t begin, std::size_t end) {
            for (std::size_t b = begin; b < end; ++b) {
                const uint32_t by = uint32_t(b % s.blocks[1]), bz = bz0 + uint32_t(b / s.blocks[1]);
                uint8_t* m = &s.alpha_max[(std::size_t(bz) * s.blocks[1] + by) * s.blocks[0]];
                for (uint32_t z = bz * kOccupancyBlock; z < std::min((bz + 1) * kOccupancyBlock, z1); ++z)
                    for (uint32_t y = by * kOccupancyBlock; y < std::min((by + 1) * kOccupancyBlock, v.dims[1]); ++y) {
                        const uint8_t* row = slab.texel(0, y, z - z0);
                        for (uint32_t x = 0; x < v.dims[0]; ++x)
                            m[x / kOccupancyBlock] = std::max(m[x / kOccupancyBlock], row[4 * x + 3]);
                    }
            }
        });
    }
    return s;
}

ValueRange summarised_region_range(const Volume& v, const OccupancySummary& s, const Region& r, WorkerPool* pool) {
    if (!s.scalar || s.dims != v.dims) throw std::invalid_argument("summarised_region_range: not this volume's scalar summary");
    // The voxels [in0, in1) of each axis that whole blocks inside r cover: a block ends at
    // the next multiple of 4 or at the volume's end.
    std::array<uint32_t, 3> b0{}, b1{}, in0{}, in1{};
    bool interior = true;
    for (int a = 0; a < 3; ++a) {
        const uint32_t lo = r.origin[a], hi = r.origin[a] + r.dims[a];
        b0[a] = (lo + kOccupancyBlock - 1) / kOccupancyBlock;
        b1[a] = hi == v.dims[a] ? s.blocks[a] : hi / kOccupancyBlock;
        in0[a] = b0[a] * kOccupancyBlock;
        in1[a] = std::min(b1[a] * kOccupancyBlock, v.dims[a]);
        interior = interior && b1[a] > b0[a];
    }
    if (!interior) return region_range(v, r, pool);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (uint32_t bz = b0[2]; bz < b1[2]; ++bz)
        for (uint32_t by = b0[1]; by < b1[1]; ++by) {
            const std::size_t row = (std::size_t(bz) * s.blocks[1] + by) * s.blocks[0];
            for (uint32_t bx = b0[0]; bx < b1[0]; ++bx) lo = std::min(lo, s.lo[row + bx]), hi = std::max(hi, s.hi[row + bx]);
        }
    // The shell of r outside the interior box: below and above it along x over all of r,
    // then along y within the interior's x, then along z within its x and y.
    auto fold = [&](std::array<uint32_t, 3> a, std::array<uint32_t, 3> b) {
        if (a[0] >= b[0] || a[1] >= b[1] || a[2] >= b[2]) return;
        const ValueRange part = region_range(v, Region{a, {b[0] - a[0], b[1] - a[1], b[2] - a[2]}}, pool);
        lo = std::min(lo, part.min), hi = std::max(hi, part.max);
    };
    const std::array<uint32_t, 3> r0 = r.origin, r1{r.origin[0] + r.dims[0], r.origin[1] + r.dims[1], r.origin[2] + r.dims[2]};
    fold(r0, {in0[0], r1[1], r1[2]});
    fold({in1[0], r0[1], r0[2]}, r1);
    fold({in0[0], r0[1], r0[2]}, {in1[0], in0[1], r1[2]});
    fold({in0[0], in1[1], r0[2]}, {in1[0], r1[1], r1[2]});
    fold({in0[0], in0[1], r0[2]}, {in1[0], in1[1], in0[2]});
    fold({in0[0], in0[1], in1[2]}, {in1[0], in1[1], r1[2]});
    return {lo, hi};
}

ValueRange summarised_range(const OccupancySummary& s) {
    if (!s.scalar) throw std::invalid_argument("summarised_range: not a scalar summary");
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < s.lo.size(); ++i) lo = std::min(lo, s.lo[i]), hi = std::max(hi, s.hi[i]);
    if (lo > hi) return {};  // no voxel: what value_range gives
    return {lo, hi};
}

OccupancySummary summarise_values(const Volume& v, WorkerPool& pool) {
    OccupancySummary s;
    s.dims = v.dims;
    s.blocks = block_count(v.dims);
    s.scalar = true;
    const std::size_t n = std::size_t(s.blocks[0]) * s.blocks[1] * s.blocks[2];
    // Fresh pages first touched on the pool: 29 MB for the four-volume scene's resampled CT,
    // whose faults on the calling thread were 30 ms while the other threads waited.
    resize_huge(s.lo, n, &pool);
    resize_huge(s.hi, n, &pool);
    std::visit(
        [&](const auto& samples) {
            using T = typename std::decay_t<decltype(samples)>::value_type;
            // A row of blocks at a time: the extremes of each column over the row's 4x4 rows
            // of voxels, then of each block's 4 columns (samples are finite here:
            // check_finite_values ran).
            pool.parallel_for(s.blocks[2], 1, [&](std::size_t b0, std::size_t b1) {
                std::vector<T> lo(v.dims[0]), hi(v.dims[0]);
                for (std::size_t bz = b0; bz < b1; ++bz)
                    for (uint32_t by = 0; by < s.blocks[1]; ++by) {
                        const uint32_t y0 = by * kOccupancyBlock, y1 = std::min(y0 + kOccupancyBlock, v.dims[1]);
                        const uint32_t z0 = uint32_t(bz) * kOccupancyBlock, z1 = std::min(z0 + kOccupancyBlock, v.dims[2]);
                        const T* first = &samples[(std::size_t(z0) * v.dims[1] + y0) * v.dims[0]];
                        std::copy(first, first + v.dims[0], lo.begin());
                        std::copy(first, first + v.dims[0], hi.begin());
                        for (uint32_t z = z0; z < z1; ++z)
                            for (uint32_t y = y0; y < y1; ++y)
                                fold_row(&samples[(std::size_t(z) * v.dims[1] + y) * v.dims[0]], v.dims[0], lo.data(),
                                         hi.data());
                        for (uint32_t bx = 0; bx < s.blocks[0]; ++bx) {
                            const uint32_t x0 = bx * kOccupancyBlock, x1 = std::min(x0 + kOccupancyBlock, v.dims[0]);
                            T l = lo[x0], h = hi[x0];
                            for (uint32_t x = x0 + 1; x < x1; ++x) l = std::min(l, lo[x]), h = std::max(h, hi[x]);
                            // Values, not stored samples: a negative slope swaps the ends.
                            const float a = v.rescaled(double(l)), b = v.rescaled(double(h));
                            const std::size_t i = (bz * s.blocks[1] + by) * s.blocks[0] + bx;
                            s.lo[i] = std::min(a, b), s.hi[i] = std::max(a, b);
                        }
                    }
            });
        },
        v.samples);
    return s;
}

uint32_t occupancy_apron(double half_slab) {
    // At least 2 voxels of reach, so never below kOccupancyApron (4 + 2). Past any volume's
    // size the apron covers everything anyway; the cap keeps absurd spacings in range.
    const double reach = std::clamp(std::ceil(half_slab), 2.0, double(1u << 20));
    static_assert(kOccupancyApron == 4 + 2);
    return 4 + uint32_t(reach);
}

OccupancyGrid occupancy_grid(const OccupancySummary& s, uint32_t cell, const TransferFunction& tf, ValueRange range,
                             uint32_t apron) {
    if (cell == 0 || cell % kOccupancyBlock != 0)
        throw Error("occupancy cells must be a positive multiple of 4 voxels, not " + std::to_string(cell));
    OccupancyGrid g;
    g.cell = cell;
    for (int a = 0; a < 3; ++a) g.cells[a] = (s.dims[a] + cell - 1) / cell;
    g.occupied.assign(std::size_t(g.cells[0]) * g.cells[1] * g.cells[2], 0);
    // Which blocks show anything, then each cell from the blocks within the apron of it.
    std::vector<uint8_t> shows(s.scalar ? s.lo.size() : s.alpha_max.size());
    for (std::size_t i = 0; i < shows.size(); ++i)
        shows[i] = s.scalar ? any_visible(tf, range, s.lo[i], s.hi[i]) : s.alpha_max[i] > 0;
    for (uint32_t cz = 0; cz < g.cells[2]; ++cz)
        for (uint32_t cy = 0; cy < g.cells[1]; ++cy)
            for (uint32_t cx = 0; cx < g.cells[0]; ++cx) {
                const uint32_t c[3] = {cx, cy, cz};
                uint32_t b0[3], b1[3];
                for (int a = 0; a < 3; ++a) {
                    const int64_t v0 = int64_t(c[a]) * cell - apron;
                    const int64_t v1 = int64_t(c[a] + 1) * cell + apron;  // exclusive
                    b0[a] = uint32_t(std::max<int64_t>(v0, 0) / kOccupancyBlock);
                    b1[a] = uint32_t(std::min<int64_t>((v1 + kOccupancyBlock - 1) / kOccupancyBlock, s.blocks[a]));
                }
                bool any = false;
                for (uint32_t bz = b0[2]; bz < b1[2] && !any; ++bz)
                    for (uint32_t by = b0[1]; by < b1[1] && !any; ++by)
                        for (uint32_t bx = b0[0]; bx < b1[0] && !any; ++bx)
                            any = shows[(std::size_t(bz) * s.blocks[1] + by) * s.blocks[0] + bx] != 0;
                g.occupied[(std::size_t(cz) * g.cells[1] + cy) * g.cells[0] + cx] = any ? 1 : 0;
            }
    return g;
}

std::vector<VoxelBox> occupied_boxes(const OccupancyGrid& g, const BrickPlan& brick) {
    // The cells the brick's interior overlaps, as a local grid.
    uint32_t c0[3], n[3];
    for (int a = 0; a < 3; ++a) {
        c0[a] = brick.interior_origin[a] / g.cell;
        const uint32_t c1 = (brick.interior_origin[a] + brick.interior_dims[a] + g.cell - 1) / g.cell;
        n[a] = c1 - c0[a];
    }
    auto occupied = [&](uint32_t x, uint32_t y, uint32_t z) {
        return g.occupied[(std::size_t(c0[2] + z) * g.cells[1] + c0[1] + y) * g.cells[0] + c0[0] + x] != 0;
    };
    // Greedy merge in cell units: x runs, grown along y while the same run is occupied, then
    // along z while the same rectangle is; `taken` marks cells already in a box.
    const std::size_t local_cells = std::size_t(n[0]) * n[1] * n[2];
    std::vector<uint8_t> taken(local_cells, 0);
    auto free_cell = [&](uint32_t x, uint32_t y, uint32_t z) {
        return occupied(x, y, z) && !taken[(std::size_t(z) * n[1] + y) * n[0] + x];
    };
    std::vector<VoxelBox> out;
    for (uint32_t z = 0; z < n[2]; ++z)
        for (uint32_t y = 0; y < n[1]; ++y)
            for (uint32_t x = 0; x < n[0]; ++x) {
                if (!free_cell(x, y, z)) continue;
                uint32_t x1 = x + 1;
                while (x1 < n[0] && free_cell(x1, y, z)) ++x1;
                auto row_free = [&](uint32_t yy, uint32_t zz) {
                    for (uint32_t xx = x; xx < x1; ++xx)
                        if (!free_cell(xx, yy, zz)) return false;
                    return true;
                };
                uint32_t y1 = y + 1;
                while (y1 < n[1] && row_free(y1, z)) ++y1;
                uint32_t z1 = z + 1;
                for (; z1 < n[2]; ++z1) {
                    bool all = true;
                    for (uint32_t yy = y; yy < y1 && all; ++yy) all = row_free(yy, z1);
                    if (!all) break;
                }
                for (uint32_t zz = z; zz < z1; ++zz)
                    for (uint32_t yy = y; yy < y1; ++yy)
                        for (uint32_t xx = x; xx < x1; ++xx) taken[(std::size_t(zz) * n[1] + yy) * n[0] + xx] = 1;
                // Back to voxels, inside the interior.
                const uint32_t lo_c[3] = {x, y, z}, hi_c[3] = {x1, y1, z1};
                VoxelBox b;
                for (int a = 0; a < 3; ++a) {
                    const uint32_t i0 = brick.interior_origin[a], i1 = i0 + brick.interior_dims[a];
                    b.lo[a] = std::max(i0, (c0[a] + lo_c[a]) * g.cell);
                    b.hi[a] = std::min(i1, (c0[a] + hi_c[a]) * g.cell);
                }
                out.push_back(b);
            }
    return out;
}

}  // namespace voltex

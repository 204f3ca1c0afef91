// The BC3 encoder: whole blocks from their two halves (bc3_colour_endpoints.h and
// bc3_alpha_endpoints.h), and whole volumes, block row by block row on the worker pool.
//
// Colour and alpha halves are independent, so each is fitted on its own. Blocks that are
// all zero, constant, or constant in one half take exact fast paths; all-zero blocks, most
// of a classified volume, are recognised in the rows themselves.
#include <atomic>
#include <cstring>
#include <stdexcept>

#include "codec/bc3_alpha_endpoints.h"
#include "codec/bc3_block.h"
#include "codec/bc3_colour_endpoints.h"
#include "codec/bc3_gray_endpoints.h"

namespace voltex {
namespace {

using bc::Block;

// All 64 bytes zero: eight 64-bit words OR-ed together.
inline bool all_zero(const uint8_t* p) {
    uint64_t w[8];
    std::memcpy(w, p, 64);
    return ((w[0] | w[1]) | (w[2] | w[3]) | ((w[4] | w[5]) | (w[6] | w[7]))) == 0;
}

// A block that is not all zero; a half is constant where its minima equal its maxima.
template <Bc3Quality Q>
Bc3BlockKind encode_loaded_block(const Block& blk, uint8_t out[16]) {
    const bool flat_colour = blk.lo[0] == blk.hi[0] && blk.lo[1] == blk.hi[1] && blk.lo[2] == blk.hi[2];
    const bool flat_alpha = blk.lo[3] == blk.hi[3];
    if (flat_alpha) bc::write_alpha(out, blk.lo[3], blk.lo[3], 0);  // a0 = a1: 6-value mode, entry 0 exact
    else bc::encode_alpha<Q>(blk.a, blk.lo[3], blk.hi[3], out);
    if (flat_colour) {
        bc::encode_colour_single(blk.lo[0], blk.lo[1], blk.lo[2], out + 8);
        if (blk.lo[0] == blk.lo[1] && blk.lo[0] == blk.lo[2]) bc::keep_gray(out + 8);
    } else if (bc::is_gray(blk)) {
        bc::encode_colour_gray<Q>(blk, out + 8);
    } else {
        bc::encode_colour<Q>(blk, out + 8);
    }
    return flat_colour && flat_alpha ? Bc3BlockKind::Constant : Bc3BlockKind::General;
}

template <Bc3Quality Q>
Bc3BlockKind encode_block(const uint8_t rgba[64], uint8_t out[16]) {
    if (all_zero(rgba)) {
        std::memset(out, 0, 16);  // a0 = a1 = 0 and c0 = c1 = 0: every texel decodes to 0
        return Bc3BlockKind::Transparent;
    }
    Block blk;
    bc::simd::load_block(rgba, blk);
    return encode_loaded_block<Q>(blk, out);
}

struct BlockCounts {
    uint64_t transparent = 0, constant = 0;
};

// Full blocks of one block row from `bx` on, four at a time: a zero test for each, and
// groups of four transparent blocks (the common case) out in one go. Returns the first
// block not encoded; the scalar twin encodes none and leaves them all to the caller.
namespace scalar {
template <Bc3Quality Q>
uint32_t encode_four_at_a_time(const uint8_t* const*, uint32_t bx, uint32_t, uint8_t*&, BlockCounts&) {
    return bx;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
template <Bc3Quality Q>
uint32_t encode_four_at_a_time(const uint8_t* const* rows, uint32_t bx, uint32_t full, uint8_t*& out,
                               BlockCounts& n) {
    for (; bx + 4 <= full; bx += 4, out += 64) {
        __m128i v[4][4];
        int zero = 0;  // bit b: block bx + b is all zero
        for (int b = 0; b < 4; ++b) {
            for (int y = 0; y < 4; ++y)
                v[b][y] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[y] + 16 * (bx + b)));
            __m128i any = _mm_or_si128(_mm_or_si128(v[b][0], v[b][1]), _mm_or_si128(v[b][2], v[b][3]));
            zero |= (_mm_movemask_epi8(_mm_cmpeq_epi8(any, _mm_setzero_si128())) == 0xFFFF) << b;
        }
        for (int b = 0; b < 4; ++b) {
            if (zero >> b & 1) {
                _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 16 * b), _mm_setzero_si128());
                ++n.transparent;
                continue;
            }
            Block blk;
            bc::sse2::load_block(v[b][0], v[b][1], v[b][2], v[b][3], blk);
            n.constant += encode_loaded_block<Q>(blk, out + 16 * b) == Bc3BlockKind::Constant;
        }
    }
    return bx;
}
}  // namespace sse2
namespace simd = sse2;
#else
namespace simd = scalar;
#endif

// Block rows [begin, end) of the volume (row r = block row r % bh of slice r / bh).
template <Bc3Quality Q>
void encode_rows(const RgbaVolume& src, std::size_t begin, std::size_t end, uint8_t* out, BlockCounts& total) {
    // Counters in a local: through a reference, every uint8_t store to `out` (which may
    // alias it) would put a load and a store of each counter in every iteration.
    BlockCounts n;
    const uint32_t w = src.dims[0], h = src.dims[1];
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4, full = w / 4;
    alignas(16) uint8_t texels[64];
    for (std::size_t r = begin; r < end; ++r) {
        uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
        const uint8_t* rows[4];
        for (uint32_t y = 0; y < 4; ++y) rows[y] = src.texel(0, std::min(4 * by + y, h - 1), z);
        uint32_t bx = simd::encode_four_at_a_time<Q>(rows, 0, full, out, n);
        // The rest of the row, and the partial block at its end (edge replication).
        for (; bx < bw; ++bx, out += 16) {
            if (bx < full) {
                for (int y = 0; y < 4; ++y) std::memcpy(texels + 16 * y, rows[y] + 16 * bx, 16);
            } else {
                gather_bc3_block(src, bx, by, z, texels);
            }
            Bc3BlockKind kind = encode_block<Q>(texels, out);
            n.transparent += kind == Bc3BlockKind::Transparent;
            n.constant += kind == Bc3BlockKind::Constant;
        }
    }
    total.transparent += n.transparent, total.constant += n.constant;
}

}  // namespace

Bc3BlockKind encode_bc3_block_kind(const uint8_t rgba[64], uint8_t out[16], Bc3Quality q) {
    switch (q) {
    case Bc3Quality::Fast: return encode_block<Bc3Quality::Fast>(rgba, out);
    case Bc3Quality::Balanced: return encode_block<Bc3Quality::Balanced>(rgba, out);
    case Bc3Quality::Best: break;
    }
    return encode_block<Bc3Quality::Best>(rgba, out);
}

void encode_bc3_block(const uint8_t rgba[64], uint8_t out[16], Bc3Quality q) {
    encode_bc3_block_kind(rgba, out, q);
}

bool encode_bc3_volume(const RgbaVolume& src, Bc3Quality q, WorkerPool& pool, uint8_t* out,
                       Bc3Stats* stats, const CancelToken* cancel, const ProgressFn& progress) {
    if (src.rgba.size() != 4 * src.voxel_count())
        throw std::invalid_argument("RgbaVolume: rgba holds " + std::to_string(src.rgba.size()) +
                                    " bytes, dims need " + std::to_string(4 * src.voxel_count()));
    const uint32_t bw = (src.dims[0] + 3) / 4, bh = (src.dims[1] + 3) / 4;
    std::atomic<uint64_t> transparent{0}, constant{0};
    bool ok = pool.parallel_for(
        std::size_t(bh) * src.dims[2], block_rows_per_chunk(bw),
        [&](std::size_t begin, std::size_t end) {
            BlockCounts n;
            uint8_t* dst = out + begin * bw * 16;
            switch (q) {
            case Bc3Quality::Fast: encode_rows<Bc3Quality::Fast>(src, begin, end, dst, n); break;
            case Bc3Quality::Balanced: encode_rows<Bc3Quality::Balanced>(src, begin, end, dst, n); break;
            case Bc3Quality::Best: encode_rows<Bc3Quality::Best>(src, begin, end, dst, n); break;
            }
            transparent += n.transparent;
            constant += n.constant;
        },
        cancel, progress);
    if (stats) {
        stats->blocks = uint64_t(bw) * bh * src.dims[2];
        stats->transparent_blocks = transparent.load();
        stats->constant_blocks = constant.load();
    }
    return ok;
}

void gather_bc3_block(const RgbaVolume& v, uint32_t bx, uint32_t by, uint32_t z,
                      uint8_t rgba[64]) {
    const uint32_t x0 = 4 * bx, y0 = 4 * by;
    for (uint32_t y = 0; y < 4; ++y) {
        const uint8_t* row = v.texel(0, std::min(y0 + y, v.dims[1] - 1), z);
        if (x0 + 4 <= v.dims[0]) {
            std::memcpy(rgba + 16 * y, row + 4 * x0, 16);
        } else {
            for (uint32_t x = 0; x < 4; ++x)
                std::memcpy(rgba + 16 * y + 4 * x, row + 4 * std::min(x0 + x, v.dims[0] - 1), 4);
        }
    }
}

}  // namespace voltex

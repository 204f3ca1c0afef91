// The BC4 encoder: 4x4 blocks of 8-bit scalars, block row by block row on the worker pool.
// A block of one value is exact with a0 = a1 (6-value mode, every index 0); any other goes
// to the alpha endpoint search that BC3 uses.
#include <atomic>
#include <stdexcept>

#include "codec/bc3_alpha_endpoints.h"
#include "codec/bc4_block.h"

namespace voltex {
namespace {

// `a` aligned to 16 bytes (the kernels load aligned). Returns whether the block is constant.
template <Bc3Quality Q>
bool encode_block(const uint8_t a[16], int lo, int hi, uint8_t out[8]) {
    if (lo == hi) {
        bc::write_alpha(out, lo, lo, 0);
        return true;
    }
    bc::encode_alpha<Q>(a, lo, hi, out);
    return false;
}

// 16 values of one block from four rows of 8-bit values, x from x0 (edge replication past
// the width), with their minimum and maximum.
struct ScalarBlock {
    alignas(16) uint8_t v[16];
    int lo, hi;
};

namespace scalar {
inline void gather(const uint8_t* const rows[4], uint32_t x0, uint32_t width, ScalarBlock& b) {
    for (int y = 0; y < 4; ++y)
        for (uint32_t x = 0; x < 4; ++x) b.v[4 * y + x] = rows[y][std::min(x0 + x, width - 1)];
    int lo = 255, hi = 0;
    for (uint8_t x : b.v) lo = std::min(lo, int(x)), hi = std::max(hi, int(x));
    b.lo = lo, b.hi = hi;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
// Full blocks: four 4-byte rows into one register, minimum and maximum by halving.
inline void gather(const uint8_t* const rows[4], uint32_t x0, uint32_t width, ScalarBlock& b) {
    if (x0 + 4 > width) return scalar::gather(rows, x0, width, b);
    int32_t r[4];
    for (int y = 0; y < 4; ++y) std::memcpy(&r[y], rows[y] + x0, 4);
    __m128i v = _mm_set_epi32(r[3], r[2], r[1], r[0]);
    _mm_store_si128(reinterpret_cast<__m128i*>(b.v), v);
    __m128i l = _mm_min_epu8(v, _mm_srli_si128(v, 8)), h = _mm_max_epu8(v, _mm_srli_si128(v, 8));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 4)), h = _mm_max_epu8(h, _mm_srli_si128(h, 4));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 2)), h = _mm_max_epu8(h, _mm_srli_si128(h, 2));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 1)), h = _mm_max_epu8(h, _mm_srli_si128(h, 1));
    b.lo = _mm_cvtsi128_si32(l) & 0xFF, b.hi = _mm_cvtsi128_si32(h) & 0xFF;
}
}  // namespace sse2
namespace simd = sse2;
#else
namespace simd = scalar;
#endif

template <Bc3Quality Q>
void encode_rows(const uint8_t* values, std::array<uint32_t, 3> dims, std::size_t begin,
                 std::size_t end, uint8_t* out, uint64_t& constant_out) {
    uint64_t constant = 0;
    const uint32_t w = dims[0], h = dims[1];
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4;
    ScalarBlock b;
    for (std::size_t r = begin; r < end; ++r) {
        const uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
        const uint8_t* rows[4];
        for (uint32_t y = 0; y < 4; ++y)
            rows[y] = values + (std::size_t(z) * h + std::min(4 * by + y, h - 1)) * w;
        for (uint32_t bx = 0; bx < bw; ++bx, out += 8) {
            simd::gather(rows, 4 * bx, w, b);
            constant += encode_block<Q>(b.v, b.lo, b.hi, out);
        }
    }
    constant_out += constant;
}

}  // namespace

void encode_bc4_block(const uint8_t values[16], uint8_t out[8], Bc3Quality q) {
    alignas(16) uint8_t v[16];
    std::memcpy(v, values, 16);
    int lo = 255, hi = 0;
    for (uint8_t x : v) lo = std::min(lo, int(x)), hi = std::max(hi, int(x));
    switch (q) {
    case Bc3Quality::Fast: encode_block<Bc3Quality::Fast>(v, lo, hi, out); return;
    case Bc3Quality::Balanced: encode_block<Bc3Quality::Balanced>(v, lo, hi, out); return;
    case Bc3Quality::Best: encode_block<Bc3Quality::Best>(v, lo, hi, out); return;
    }
}

void decode_bc4_block(const uint8_t in[8], uint8_t values[16], bc::Rounding rounding) {
    bc::decode_alpha_half(in, values, rounding);
}

bool encode_bc4_volume(const ScalarTexels& src, Bc3Quality q, WorkerPool& pool, uint8_t* out,
                       uint64_t* constant_blocks, const CancelToken* cancel, const ProgressFn& progress) {
    if (src.values.size() != src.voxel_count())
        throw std::invalid_argument("ScalarTexels: holds " + std::to_string(src.values.size()) +
                                    " values, dims need " + std::to_string(src.voxel_count()));
    // The 8-bit values once, in parallel: the blocks then read plain bytes.
    std::vector<uint8_t> v8(src.values.size());
    const std::size_t n = v8.size();
    if (!pool.parallel_for(
            n, 1 << 16,
            [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) v8[i] = to_unorm8(src.values[i]);
            },
            cancel))
        return false;
    return encode_bc4_bytes(v8.data(), src.dims, q, pool, out, constant_blocks, cancel, progress);
}

bool encode_bc4_bytes(const uint8_t* values, std::array<uint32_t, 3> dims, Bc3Quality q, WorkerPool& pool,
                      uint8_t* out, uint64_t* constant_blocks, const CancelToken* cancel, const ProgressFn& progress) {
    const uint32_t bw = (dims[0] + 3) / 4, bh = (dims[1] + 3) / 4;
    std::atomic<uint64_t> constant{0};
    bool ok = pool.parallel_for(
        std::size_t(bh) * dims[2], block_rows_per_chunk(bw),
        [&](std::size_t begin, std::size_t end) {
            uint64_t nc = 0;
            uint8_t* dst = out + begin * bw * 8;
            switch (q) {
            case Bc3Quality::Fast: encode_rows<Bc3Quality::Fast>(values, dims, begin, end, dst, nc); break;
            case Bc3Quality::Balanced: encode_rows<Bc3Quality::Balanced>(values, dims, begin, end, dst, nc); break;
            case Bc3Quality::Best: encode_rows<Bc3Quality::Best>(values, dims, begin, end, dst, nc); break;
            }
            constant += nc;
        },
        cancel, progress);
    if (constant_blocks) *constant_blocks = constant.load();
    return ok;
}

}  // namespace voltex

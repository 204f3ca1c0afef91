// What the BC encoder kernels work on, and how kernels come in pairs.
//
// A block is held in channel planes (16-bit colour lanes, 8-bit alpha) with its per-channel
// minima and maxima; indices are one byte a texel. Every hot kernel exists twice, side by
// side in the kernel headers: a portable version in namespace `scalar` and an SSE2 version
// in namespace `sse2` (SSE2 is the x86-64 baseline), writing the same bytes. Encoder code
// calls `simd::kernel`, which is the SSE2 version where the compiler has SSE2 and
// VOLTEX_BC_SCALAR is not defined, and the scalar one otherwise; tests build the encoder a
// second time with VOLTEX_BC_SCALAR and compare (tests/test_bc3_scalar.cpp).
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "codec/bc_format.h"

#if defined(__SSE2__) && !defined(VOLTEX_BC_SCALAR)
#include <emmintrin.h>
#define VOLTEX_BC_SSE2 1
#else
#define VOLTEX_BC_SSE2 0
#endif

namespace voltex::bc {

struct Block {
    alignas(16) int16_t r[16], g[16], b[16];
    alignas(16) uint8_t a[16];
    alignas(8) uint8_t lo[4];  // per-channel minimum (r, g, b, a)...
    uint8_t hi[4];             // ...and maximum, right after it (one 8-byte store)
};

// An endpoint pair as expanded 8-bit colours, in the lanes of one SSE2 register:
// r0 g0 b0 0 r1 g1 b1 0.
struct Endpoints {
    alignas(16) int16_t x[8];
};

struct Indices {
    alignas(16) uint8_t k[16];  // palette entry of each texel
};

#if VOLTEX_BC_SSE2
namespace sse2 {

inline __m128i load(const void* p) { return _mm_load_si128(static_cast<const __m128i*>(p)); }
inline void store(void* p, __m128i v) { _mm_store_si128(static_cast<__m128i*>(p), v); }

// Sums of the four 32-bit lanes of a, b, c, d, as the lanes of one vector.
inline __m128i hsum4(__m128i a, __m128i b, __m128i c, __m128i d) {
    __m128i ab = _mm_add_epi32(_mm_unpacklo_epi32(a, b), _mm_unpackhi_epi32(a, b));
    __m128i cd = _mm_add_epi32(_mm_unpacklo_epi32(c, d), _mm_unpackhi_epi32(c, d));
    return _mm_add_epi32(_mm_unpacklo_epi64(ab, cd), _mm_unpackhi_epi64(ab, cd));
}

inline int hsum(__m128i v) {
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtsi128_si32(v);
}

// Sum of the 16 bytes.
inline int byte_sum(__m128i v) {
    __m128i s = _mm_sad_epu8(v, _mm_setzero_si128());
    return _mm_cvtsi128_si32(_mm_add_epi32(s, _mm_srli_si128(s, 8)));
}

}  // namespace sse2
#endif

// --- Loading a block: 16 RGBA8 texels in raster order -> planes, minima, maxima ----------

namespace scalar {
inline void load_block(const uint8_t* rgba, Block& blk) {
    for (int c = 0; c < 4; ++c) blk.lo[c] = 255, blk.hi[c] = 0;
    for (int i = 0; i < 16; ++i) {
        blk.r[i] = rgba[4 * i], blk.g[i] = rgba[4 * i + 1], blk.b[i] = rgba[4 * i + 2];
        blk.a[i] = rgba[4 * i + 3];
        for (int c = 0; c < 4; ++c) {
            blk.lo[c] = std::min(blk.lo[c], rgba[4 * i + c]);
            blk.hi[c] = std::max(blk.hi[c], rgba[4 * i + c]);
        }
    }
}
}  // namespace scalar

#if VOLTEX_BC_SSE2
namespace sse2 {
// The block from its four rows (texels 0-3, 4-7, 8-11, 12-15) in registers.
inline void load_block(__m128i v0, __m128i v1, __m128i v2, __m128i v3, Block& blk) {
    // Transpose by three rounds of byte interleaving: texels 0-7 and 8-15 of each channel
    // end up side by side (i: r0-7 g0-7, j: b0-7 a0-7, k and l the same for 8-15).
    __m128i a = _mm_unpacklo_epi8(v0, v1), b = _mm_unpackhi_epi8(v0, v1);
    __m128i c = _mm_unpacklo_epi8(v2, v3), d = _mm_unpackhi_epi8(v2, v3);
    __m128i e = _mm_unpacklo_epi8(a, b), f = _mm_unpackhi_epi8(a, b);
    __m128i g = _mm_unpacklo_epi8(c, d), h = _mm_unpackhi_epi8(c, d);
    __m128i i = _mm_unpacklo_epi8(e, f), j = _mm_unpackhi_epi8(e, f);
    __m128i k = _mm_unpacklo_epi8(g, h), l = _mm_unpackhi_epi8(g, h);
    const __m128i zero = _mm_setzero_si128();
    store(blk.r, _mm_unpacklo_epi8(i, zero)), store(blk.r + 8, _mm_unpacklo_epi8(k, zero));
    store(blk.g, _mm_unpackhi_epi8(i, zero)), store(blk.g + 8, _mm_unpackhi_epi8(k, zero));
    store(blk.b, _mm_unpacklo_epi8(j, zero)), store(blk.b + 8, _mm_unpacklo_epi8(l, zero));
    store(blk.a, _mm_unpackhi_epi64(j, l));
    // Channel minima and maxima: lanes first, then across the four texels of a vector.
    __m128i lo = _mm_min_epu8(_mm_min_epu8(v0, v1), _mm_min_epu8(v2, v3));
    __m128i hi = _mm_max_epu8(_mm_max_epu8(v0, v1), _mm_max_epu8(v2, v3));
    lo = _mm_min_epu8(lo, _mm_shuffle_epi32(lo, _MM_SHUFFLE(1, 0, 3, 2)));
    hi = _mm_max_epu8(hi, _mm_shuffle_epi32(hi, _MM_SHUFFLE(1, 0, 3, 2)));
    lo = _mm_min_epu8(lo, _mm_shuffle_epi32(lo, _MM_SHUFFLE(2, 3, 0, 1)));
    hi = _mm_max_epu8(hi, _mm_shuffle_epi32(hi, _MM_SHUFFLE(2, 3, 0, 1)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(blk.lo), _mm_unpacklo_epi32(lo, hi));
}

inline void load_block(const uint8_t* rgba, Block& blk) {
    const __m128i* s = reinterpret_cast<const __m128i*>(rgba);
    load_block(_mm_loadu_si128(s), _mm_loadu_si128(s + 1), _mm_loadu_si128(s + 2), _mm_loadu_si128(s + 3), blk);
}
}  // namespace sse2
#endif

// --- Index packing: one index per byte in texel order -> the bit field of the block ------

namespace scalar {
inline uint32_t pack2(const Indices& ix) {
    uint32_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint32_t(ix.k[i]) << (2 * i);
    return bits;
}

inline uint64_t pack3(const Indices& ix) {
    uint64_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint64_t(ix.k[i]) << (3 * i);
    return bits;
}
}  // namespace scalar

#if VOLTEX_BC_SSE2
namespace sse2 {
// Fold neighbouring lanes together until each 64-bit half holds 8 indices.
inline uint32_t pack2(const Indices& ix) {
    __m128i v = load(ix.k);
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi16(0x00FF)), _mm_srli_epi16(v, 6));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi32(0xFFFF)), _mm_srli_epi32(v, 12));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set_epi32(0, -1, 0, -1)), _mm_srli_epi64(v, 24));
    uint32_t lo = uint32_t(_mm_cvtsi128_si32(v)) & 0xFFFF;
    uint32_t hi = uint32_t(_mm_cvtsi128_si32(_mm_srli_si128(v, 8))) & 0xFFFF;
    return lo | hi << 16;
}

inline uint64_t pack3(const Indices& ix) {
    __m128i v = load(ix.k);
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi16(0x00FF)), _mm_srli_epi16(v, 5));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi32(0xFFFF)), _mm_srli_epi32(v, 10));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set_epi32(0, -1, 0, -1)), _mm_srli_epi64(v, 20));
    uint64_t lo = uint32_t(_mm_cvtsi128_si32(v)) & 0xFFFFFF;
    uint64_t hi = uint32_t(_mm_cvtsi128_si32(_mm_srli_si128(v, 8))) & 0xFFFFFF;
    return lo | hi << 24;
}
}  // namespace sse2
#endif

// The kernels encoder code calls. An alias of a namespace, so the kernel headers that
// extend `scalar` and `sse2` after this line are reached through it too.
#if VOLTEX_BC_SSE2
namespace simd = sse2;
#else
namespace simd = scalar;
#endif

}  // namespace voltex::bc

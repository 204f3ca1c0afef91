// The row kernels of bc3's straight colour (classify_straight_region in classify.cpp): each
// voxel's opacity-weighted mean colour over its 3x3x3 neighbourhood, as a box filter. The
// nine neighbour rows are added column by column (add_weighted_row), then each texel adds
// three columns and takes the rounded mean (straight_row).
//
// Each kernel has an SSE2 form and a portable one that must give the same integers; both are
// here so that tests/test_straight_kernels.cpp can hold them to it. The dispatching
// functions below take SSE2 where the compiler targets it.
#pragma once
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace voltex::straight {

// A voxel's own colour counts kSelfWeight times a neighbour's.
constexpr uint32_t kSelfWeight = 48;

// Adds `count` RGBA8 texels to their column sums: colour x opacity in the first three of
// each texel's four sums and opacity in the fourth.
inline void add_weighted_row_portable(const uint8_t* n, uint32_t count, uint32_t* sums) {
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t alpha = n[4 * i + 3];
        for (int c = 0; c < 3; ++c) sums[4 * i + c] += uint32_t(n[4 * i + c]) * alpha;
        sums[4 * i + 3] += alpha;
    }
}

// One texel of straight colour from the sums of its three columns `c` (the column before
// it, its own, the one after: four sums each) and its own classified texel `s`: the
// rounded opacity-weighted mean, with the texel's own weight kSelfWeight times, and its own
// opacity. Returns the weight (0: transparent with nothing visible near; the colour is 0).
inline uint32_t straight_texel_portable(const uint32_t* c, const uint8_t* s, uint8_t* out) {
    const uint32_t extra = s[3] * (kSelfWeight - 1);
    uint32_t weight = extra, sum[3] = {s[0] * extra, s[1] * extra, s[2] * extra};
    for (int k = 0; k < 3; ++k) {
        for (int ch = 0; ch < 3; ++ch) sum[ch] += c[4 * k + ch];
        weight += c[4 * k + 3];
    }
    for (int ch = 0; ch < 3; ++ch) out[ch] = weight ? uint8_t((sum[ch] + weight / 2) / weight) : 0;
    out[3] = s[3];
    return weight;
}

#if defined(__SSE2__)
// GCC 12 leaves the portable loop scalar (strided bytes, widening products).
inline void add_weighted_row_sse2(const uint8_t* n, uint32_t count, uint32_t* sums) {
    uint32_t i = 0;
    const __m128i zero = _mm_setzero_si128();
    // Multiplier lanes: opacity for r, g, b and 1 for a itself.
    const __m128i rgb_mask = _mm_set_epi16(0, -1, -1, -1, 0, -1, -1, -1);
    const __m128i alpha_one = _mm_set_epi16(1, 0, 0, 0, 1, 0, 0, 0);
    for (; i + 4 <= count; i += 4) {
        const __m128i texels = _mm_loadu_si128(reinterpret_cast<const __m128i*>(n + 4 * std::size_t(i)));
        for (int half = 0; half < 2; ++half) {
            const __m128i t = half ? _mm_unpackhi_epi8(texels, zero) : _mm_unpacklo_epi8(texels, zero);
            const __m128i alpha = _mm_shufflehi_epi16(_mm_shufflelo_epi16(t, 0xFF), 0xFF);
            const __m128i products = _mm_mullo_epi16(t, _mm_or_si128(_mm_and_si128(alpha, rgb_mask), alpha_one));
            __m128i* s0 = reinterpret_cast<__m128i*>(sums + 4 * (std::size_t(i) + 2 * half));
            _mm_storeu_si128(s0, _mm_add_epi32(_mm_loadu_si128(s0), _mm_unpacklo_epi16(products, zero)));
            _mm_storeu_si128(s0 + 1, _mm_add_epi32(_mm_loadu_si128(s0 + 1), _mm_unpackhi_epi16(products, zero)));
        }
    }
    add_weighted_row_portable(n + 4 * std::size_t(i), count - i, sums + 4 * std::size_t(i));
}

// The four sums in one register and the rounded mean as a float quotient, which is exact
// here: numerators stay below 2^23 (at most 255.5 x 74 x 255), and a quotient's rounding
// error (under 2^-17 below 256) is less than the 1 / weight (> 5e-5) that separates an
// inexact quotient from the next integer (the test checks both ends of every quotient of
// every weight).
inline uint32_t straight_texel_sse2(const uint32_t* c, const uint8_t* s, uint8_t* out) {
    const uint32_t extra = s[3] * (kSelfWeight - 1);
    const __m128i zero = _mm_setzero_si128();
    const __m128i sums = _mm_add_epi32(_mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c)),
                                                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(c + 4))),
                                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(c + 8)));
    uint32_t own;
    std::memcpy(&own, s, 4);
    // The texel's r, g, b and 1 (for its opacity's own weight) as 32-bit lanes, times extra.
    const __m128i own32 =
        _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(int(own & 0x00FFFFFFu) | (1 << 24)), zero), zero);
    const __m128i total = _mm_add_epi32(sums, _mm_madd_epi16(own32, _mm_set1_epi32(int(extra))));
    const uint32_t weight = uint32_t(_mm_cvtsi128_si32(_mm_shuffle_epi32(total, 0xFF)));
    const __m128 quotient = _mm_div_ps(_mm_cvtepi32_ps(_mm_add_epi32(total, _mm_set1_epi32(int(weight / 2)))),
                                       _mm_set1_ps(float(weight ? weight : 1)));
    const __m128i q = _mm_cvttps_epi32(quotient);
    const uint32_t bytes = uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(_mm_packs_epi32(q, zero), zero)));
    const uint32_t texel = (bytes & 0x00FFFFFFu) | (own & 0xFF000000u);
    std::memcpy(out, &texel, 4);
    return weight;
}
#endif

inline void add_weighted_row(const uint8_t* n, uint32_t count, uint32_t* sums) {
#if defined(__SSE2__)
    add_weighted_row_sse2(n, count, sums);
#else
    add_weighted_row_portable(n, count, sums);
#endif
}

// `n` texels of straight colour from the padded column sums of their row (`columns`: a zero
// column, then the sums of every apron column, then a zero column) and the row's classified
// texels (`self`, apron column 0 first; texel i is apron column first + i); `unseen` set
// where the weight is 0.
inline void straight_row(const uint32_t* columns, const uint8_t* self, uint32_t first, uint32_t n, uint8_t* out,
                         uint8_t* unseen) {
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t xa = first + i;
        const uint32_t* c = columns + 4 * std::size_t(xa);  // apron columns xa - 1, xa, xa + 1
        const uint8_t* s = self + 4 * std::size_t(xa);
#if defined(__SSE2__)
        unseen[i] = straight_texel_sse2(c, s, out + 4 * std::size_t(i)) == 0;
#else
        unseen[i] = straight_texel_portable(c, s, out + 4 * std::size_t(i)) == 0;
#endif
    }
}

}  // namespace voltex::straight

// The kernels of the gray-block fit (bc3_gray_endpoints.h), each as a portable version and
// an SSE2 version side by side (see bc_kernels_common.h): counts and sums of the values
// above thresholds, and indices from thresholds.
#pragma once
#include "codec/bc_kernels_common.h"

namespace voltex::bc {

// Indices with the number of texels on each palette entry.
struct GrayIndices {
    Indices ix;
    int count[4];
};

// Texels above each of three thresholds, and all of them: how many, and their sum.
struct GrayAbove {
    int n[3], s[3], sum;
};

// Entries of a palette with c0 >= c1 in increasing order of value: a texel above j of the
// three thresholds takes entry kGrayOrder[j].
constexpr int kGrayOrder[4] = {1, 3, 2, 0};

namespace scalar {
inline GrayAbove gray_above(const int16_t v[16], const int t[3]) {
    GrayAbove a = {{0, 0, 0}, {0, 0, 0}, 0};
    for (int i = 0; i < 16; ++i) {
        a.sum += v[i];
        for (int j = 0; j < 3; ++j) {
            const int above = v[i] > t[j];
            a.n[j] += above, a.s[j] += above * v[i];
        }
    }
    return a;
}

inline void gray_indices(const int16_t v[16], const int t[3], GrayIndices& gi) {
    gi.count[0] = gi.count[1] = gi.count[2] = gi.count[3] = 0;
    for (int i = 0; i < 16; ++i) {
        const int k = kGrayOrder[(v[i] > t[0]) + (v[i] > t[1]) + (v[i] > t[2])];
        gi.ix.k[i] = uint8_t(k);
        ++gi.count[k];
    }
}
}  // namespace scalar

#if VOLTEX_BC_SSE2
namespace sse2 {
inline GrayAbove gray_above(const int16_t v[16], const int t[3]) {
    const __m128i v0 = load(v), v1 = load(v + 8), minus_one = _mm_set1_epi16(-1), one = _mm_set1_epi16(1);
    __m128i n[3], s[3];
    for (int j = 0; j < 3; ++j) {
        const __m128i tj = _mm_set1_epi16(int16_t(t[j]));
        const __m128i m0 = _mm_cmpgt_epi16(v0, tj), m1 = _mm_cmpgt_epi16(v1, tj);
        n[j] = _mm_madd_epi16(_mm_add_epi16(m0, m1), minus_one);  // lanes of -1 per texel above
        s[j] = _mm_add_epi32(_mm_madd_epi16(_mm_and_si128(m0, v0), one), _mm_madd_epi16(_mm_and_si128(m1, v1), one));
    }
    const __m128i all = _mm_madd_epi16(_mm_add_epi16(v0, v1), one);
    alignas(16) int x[8];
    store(x, hsum4(n[0], n[1], n[2], all));
    store(x + 4, hsum4(s[0], s[1], s[2], all));
    return {{x[0], x[1], x[2]}, {x[4], x[5], x[6]}, x[3]};
}

inline void gray_indices(const int16_t v[16], const int t[3], GrayIndices& gi) {
    // Entry of j thresholds passed (1, 3, 2, 0): bit 0 = below t1, bit 1 = above t0, below t2.
    const __m128i t0 = _mm_set1_epi16(int16_t(t[0])), t1 = _mm_set1_epi16(int16_t(t[1]));
    const __m128i t2 = _mm_set1_epi16(int16_t(t[2]));
    const __m128i one = _mm_set1_epi16(1), two = _mm_set1_epi16(2);
    __m128i e[2], above[3] = {_mm_setzero_si128(), _mm_setzero_si128(), _mm_setzero_si128()};
    for (int h = 0; h < 2; ++h) {
        const __m128i x = load(v + 8 * h);
        const __m128i m0 = _mm_cmpgt_epi16(x, t0), m1 = _mm_cmpgt_epi16(x, t1), m2 = _mm_cmpgt_epi16(x, t2);
        e[h] = _mm_or_si128(_mm_andnot_si128(m1, one), _mm_and_si128(_mm_andnot_si128(m2, m0), two));
        above[0] = _mm_sub_epi16(above[0], m0), above[1] = _mm_sub_epi16(above[1], m1);
        above[2] = _mm_sub_epi16(above[2], m2);
    }
    store(gi.ix.k, _mm_packus_epi16(e[0], e[1]));
    alignas(16) int n[4];
    store(n, hsum4(_mm_madd_epi16(above[0], one), _mm_madd_epi16(above[1], one), _mm_madd_epi16(above[2], one),
                   _mm_setzero_si128()));
    gi.count[1] = 16 - n[0], gi.count[3] = n[0] - n[1], gi.count[2] = n[1] - n[2], gi.count[0] = n[2];
}
}  // namespace sse2
#endif

}  // namespace voltex::bc

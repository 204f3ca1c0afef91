// The alpha kernels of the BC3 encoder, also the whole of a BC4 block: exact palette fits,
// fast projected indices and the moments of least-squares endpoints, each as a portable
// version and an SSE2 version side by side (see bc_kernels_common.h).
#pragma once
#include "codec/bc_kernels_common.h"

namespace voltex::bc {

// Exact nearest palette entry for every texel's alpha, for the range [lo, hi] in 8-value
// mode (Six = false, stored as a0 = hi > a1 = lo) or 6-value mode (a0 = lo <= a1 = hi);
// returns the squared error. Both palettes sorted ascending are evenly spaced runs:
//   8-value: lo + j*(hi-lo)/7, j = 0..7            (entries 1, 7, 6, 5, 4, 3, 2, 0)
//   6-value: 0, lo + j*(hi-lo)/5 for j = 0..5, 255 (entries 6, 0, 2, 3, 4, 5, 1, 7)
// so the rank of a texel is the number of midpoints between neighbours below it: seven
// byte compares for 16 texels. The value of a rank comes back by the same arithmetic.
namespace scalar {
template <bool Six, bool WantError = true>
inline uint32_t fit_alpha(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    // base + rank*d, divided by the steps: the decoder's rounding of the exact values.
    const int base = Six ? 5 * lo + 2 : 7 * lo + 3;
    static constexpr uint8_t entry[2][8] = {{1, 7, 6, 5, 4, 3, 2, 0}, {6, 0, 2, 3, 4, 5, 1, 7}};
    int sorted[8];
    for (int r = 0; r < 8; ++r) {
        int j = Six ? std::max(r - 1, 0) : r;
        sorted[r] = Six && r == 0 ? 0 : Six && r == 7 ? 255 : (base + j * d) / (Six ? 5 : 7);
    }
    int mid[7];
    for (int r = 0; r < 7; ++r) mid[r] = (sorted[r] + sorted[r + 1]) >> 1;
    uint32_t err = 0;
    for (int i = 0; i < 16; ++i) {
        int r = 0;
        for (int m : mid) r += a[i] > m;
        int e = a[i] - sorted[r];
        if (WantError) err += uint32_t(e * e);
        ix.k[i] = entry[Six][r];
    }
    return err;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
template <bool Six, bool WantError = true>
inline uint32_t fit_alpha(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    // base + rank*d, divided by the steps: the decoder's rounding of the exact values.
    const int base = Six ? 5 * lo + 2 : 7 * lo + 3;
    // Division by 7 or 5 as a 16-bit multiply-high: exact for every x < 1800 here.
    const __m128i recip = _mm_set1_epi16(Six ? 13108 : 9363);
    const __m128i vd = _mm_set1_epi16(int16_t(d)), vbase = _mm_set1_epi16(int16_t(base));
    const __m128i zero = _mm_setzero_si128(), bias = _mm_set1_epi8(char(0x80));
    // value(r) for 16-bit ranks r (8-value: r; 6-value: 0 for r = 0, 255 for r = 7, else
    // the run at r - 1).
    auto value = [&](__m128i r) {
        __m128i j = Six ? _mm_subs_epu16(r, _mm_set1_epi16(1)) : r;
        __m128i v = _mm_mulhi_epu16(_mm_add_epi16(_mm_mullo_epi16(j, vd), vbase), recip);
        if (Six) {
            __m128i r0 = _mm_cmpeq_epi16(r, zero), r7 = _mm_cmpeq_epi16(r, _mm_set1_epi16(7));
            v = _mm_or_si128(_mm_andnot_si128(_mm_or_si128(r0, r7), v),
                             _mm_and_si128(r7, _mm_set1_epi16(255)));
        }
        return v;
    };
    // The sorted palette in eight 16-bit lanes, then the midpoints of neighbours as bytes
    // (biased for signed compares), each broadcast over 16 lanes.
    __m128i sorted = value(_mm_set_epi16(7, 6, 5, 4, 3, 2, 1, 0));
    __m128i mid = _mm_srli_epi16(_mm_add_epi16(sorted, _mm_srli_si128(sorted, 2)), 1);
    mid = _mm_xor_si128(_mm_packus_epi16(mid, mid), bias);
    __m128i m8 = _mm_unpacklo_epi8(mid, mid);
    __m128i mlo = _mm_unpacklo_epi16(m8, m8), mhi = _mm_unpackhi_epi16(m8, m8);
    __m128i x = _mm_xor_si128(load(a), bias), rank = zero;
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mlo, 0x00)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mlo, 0x55)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mlo, 0xAA)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mlo, 0xFF)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mhi, 0x00)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mhi, 0x55)));
    rank = _mm_sub_epi8(rank, _mm_cmpgt_epi8(x, _mm_shuffle_epi32(mhi, 0xAA)));
    // Squared error against the value of each rank.
    uint32_t err = 0;
    if (WantError) {
        __m128i a0 = _mm_unpacklo_epi8(load(a), zero), a1 = _mm_unpackhi_epi8(load(a), zero);
        __m128i e0 = _mm_sub_epi16(a0, value(_mm_unpacklo_epi8(rank, zero)));
        __m128i e1 = _mm_sub_epi16(a1, value(_mm_unpackhi_epi8(rank, zero)));
        err = uint32_t(hsum(_mm_add_epi32(_mm_madd_epi16(e0, e0), _mm_madd_epi16(e1, e1))));
    }
    // Rank -> palette entry.
    __m128i k;
    if (Six) {
        __m128i r0 = _mm_cmpeq_epi8(rank, zero), r1 = _mm_cmpeq_epi8(rank, _mm_set1_epi8(1));
        __m128i r6 = _mm_cmpeq_epi8(rank, _mm_set1_epi8(6));
        k = _mm_xor_si128(rank, _mm_and_si128(r0, _mm_set1_epi8(6)));
        k = _mm_xor_si128(k, _mm_and_si128(r1, _mm_set1_epi8(1)));
        k = _mm_xor_si128(k, _mm_and_si128(r6, _mm_set1_epi8(7)));
    } else {
        k = _mm_and_si128(_mm_sub_epi8(_mm_set1_epi8(8), rank), _mm_set1_epi8(7));  // 8 - r
        k = _mm_xor_si128(k, _mm_and_si128(_mm_cmpgt_epi8(_mm_set1_epi8(2), k), _mm_set1_epi8(1)));
    }
    store(ix.k, k);
    return err;
}
}  // namespace sse2
#endif

// Fast 8-value indices for the range [lo, hi] (lo < hi, lo the minimum alpha): each
// texel's position 7(a - lo)/d rounded, as (14(a - lo) + d) / 2d by a 16-bit multiply with
// the reciprocal rounded up (at most 0.06 of a step high). It ranks against the exact
// positions, not the decoder's rounded entries, so near a tie it may take the neighbour
// of the nearest entry (fit_alpha); for a third of the instructions, and fast's PSNR on
// the MRI brain did not move (41.34 dB).
namespace scalar {
inline void project_alpha8(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    const uint32_t recip = 65536u / uint32_t(2 * d) + 1;  // t * recip < 2^27 for t < 3826
    for (int i = 0; i < 16; ++i) {
        uint32_t t = uint32_t(14 * (a[i] - lo) + d);
        int k = (8 - int((t * recip) >> 16)) & 7;
        ix.k[i] = uint8_t(k < 2 ? k ^ 1 : k);
    }
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline void project_alpha8(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    const uint32_t recip = 65536u / uint32_t(2 * d) + 1;  // t * recip < 2^27 for t < 3826
    const __m128i zero = _mm_setzero_si128();
    const __m128i k14 = _mm_set1_epi16(14), vd = _mm_set1_epi16(int16_t(d));
    const __m128i vr = _mm_set1_epi16(int16_t(uint16_t(recip)));
    __m128i x = _mm_subs_epu8(load(a), _mm_set1_epi8(char(lo)));
    __m128i x0 = _mm_unpacklo_epi8(x, zero), x1 = _mm_unpackhi_epi8(x, zero);
    x0 = _mm_mulhi_epu16(_mm_add_epi16(_mm_mullo_epi16(x0, k14), vd), vr);
    x1 = _mm_mulhi_epu16(_mm_add_epi16(_mm_mullo_epi16(x1, k14), vd), vr);
    __m128i rank = _mm_packus_epi16(x0, x1);
    // Rank -> entry as in fit_alpha: 8 - r, with ranks 0 and 7 on the endpoints 1 and 0.
    __m128i k = _mm_and_si128(_mm_sub_epi8(_mm_set1_epi8(8), rank), _mm_set1_epi8(7));
    k = _mm_xor_si128(k, _mm_and_si128(_mm_cmpgt_epi8(_mm_set1_epi8(2), k), _mm_set1_epi8(1)));
    store(ix.k, k);
}
}  // namespace sse2
#endif

// Sums for least-squares alpha endpoints: over the texels on endpoint or interpolated
// entries (not the explicit 0 and 255 of 6-value mode), their count n, sum x, and with w
// the weight of a0 in steps (7ths or 5ths): sum w, sum w^2, sum w*x.
struct AlphaMoments {
    int n, x, w, ww, wx;
};

// Weight of a0 for index k, in steps: 8-value mode {7, 0, 6, 5, 4, 3, 2, 1},
// 6-value mode {5, 0, 4, 3, 2, 1, -, -}.
constexpr int kAlphaWeight8[8] = {7, 0, 6, 5, 4, 3, 2, 1};
constexpr int kAlphaWeight6[8] = {5, 0, 4, 3, 2, 1, 0, 0};

namespace scalar {
inline AlphaMoments alpha_moments(const uint8_t a[16], const Indices& ix, bool six) {
    AlphaMoments m;
    m = {0, 0, 0, 0, 0};
    for (int i = 0; i < 16; ++i) {
        int kk = ix.k[i];
        if (six && kk >= 6) continue;
        int w = six ? kAlphaWeight6[kk] : kAlphaWeight8[kk];
        m.n += 1, m.x += a[i], m.w += w, m.ww += w * w, m.wx += w * a[i];
    }
    return m;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline AlphaMoments alpha_moments(const uint8_t a[16], const Indices& ix, bool six) {
    AlphaMoments m;
    const __m128i zero = _mm_setzero_si128();
    __m128i k = load(ix.k), x = load(a);
    // w = (steps + 1 - k) for k >= 2, then k = 0 -> steps and k = 1 -> 0.
    __m128i steps = _mm_set1_epi8(six ? 5 : 7);
    __m128i w = _mm_sub_epi8(_mm_add_epi8(steps, _mm_set1_epi8(1)), k);
    __m128i k0 = _mm_cmpeq_epi8(k, zero), k1 = _mm_cmpeq_epi8(k, _mm_set1_epi8(1));
    w = _mm_or_si128(_mm_andnot_si128(_mm_or_si128(k0, k1), w), _mm_and_si128(k0, steps));
    __m128i valid = six ? _mm_cmplt_epi8(k, _mm_set1_epi8(6)) : _mm_set1_epi8(-1);
    w = _mm_and_si128(w, valid), x = _mm_and_si128(x, valid);
    __m128i w0 = _mm_unpacklo_epi8(w, zero), w1 = _mm_unpackhi_epi8(w, zero);
    __m128i x0 = _mm_unpacklo_epi8(x, zero), x1 = _mm_unpackhi_epi8(x, zero);
    m.n = byte_sum(_mm_and_si128(valid, _mm_set1_epi8(1)));
    m.x = byte_sum(x), m.w = byte_sum(w);
    m.ww = hsum(_mm_add_epi32(_mm_madd_epi16(w0, w0), _mm_madd_epi16(w1, w1)));
    m.wx = hsum(_mm_add_epi32(_mm_madd_epi16(w0, x0), _mm_madd_epi16(w1, x1)));
    return m;
}
}  // namespace sse2
#endif

// Minimum and maximum of the alphas other than 0 and 255 (lo > hi: there are none).
namespace scalar {
inline void inner_alpha_range(const uint8_t a[16], int& lo, int& hi) {
    lo = 255, hi = 0;
    for (int i = 0; i < 16; ++i) {
        int v = a[i];
        if (v != 0 && v != 255) lo = std::min(lo, v), hi = std::max(hi, v);
    }
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline void inner_alpha_range(const uint8_t a[16], int& lo, int& hi) {
    __m128i v = load(a);
    __m128i is0 = _mm_cmpeq_epi8(v, _mm_setzero_si128());
    __m128i is255 = _mm_cmpeq_epi8(v, _mm_set1_epi8(-1));
    __m128i l = _mm_or_si128(v, is0), h = _mm_andnot_si128(is255, v);  // 0 -> 255, 255 -> 0
    l = _mm_min_epu8(l, _mm_srli_si128(l, 8)), h = _mm_max_epu8(h, _mm_srli_si128(h, 8));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 4)), h = _mm_max_epu8(h, _mm_srli_si128(h, 4));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 2)), h = _mm_max_epu8(h, _mm_srli_si128(h, 2));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 1)), h = _mm_max_epu8(h, _mm_srli_si128(h, 1));
    lo = _mm_cvtsi128_si32(l) & 0xFF, hi = _mm_cvtsi128_si32(h) & 0xFF;
}
}  // namespace sse2
#endif


}  // namespace voltex::bc

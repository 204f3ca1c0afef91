// The colour kernels of the BC3 encoder, each as a portable version and an SSE2 version
// side by side (see bc_kernels_common.h): palette fits, projections, sums and moments, and
// the inset box with its diagonal.
#pragma once
#include <utility>

#include "codec/bc3_tables.h"
#include "codec/bc_kernels_common.h"

namespace voltex::bc {

#if VOLTEX_BC_SSE2
namespace sse2 {
// Codes c0, c1 expanded to 8 bits in the lanes of an Endpoints: each lane multiplies its
// channel's bits to the top and back down (r = c >> 11, g = (c << 5) >> 10,
// b = (c << 11) >> 11, all mod 2^16), then replicates them as unpack565 does.
inline __m128i expand_codes(uint16_t c0, uint16_t c1) {
    __m128i c = _mm_cvtsi32_si128(int(c0 | uint32_t(c1) << 16));
    c = _mm_unpacklo_epi64(_mm_shufflelo_epi16(c, _MM_SHUFFLE(2, 0, 0, 0)),
                           _mm_shufflelo_epi16(c, _MM_SHUFFLE(2, 1, 1, 1)));  // c0 c0 c0 0 c1 c1 c1 0
    __m128i q = _mm_mulhi_epu16(_mm_mullo_epi16(c, _mm_set_epi16(0, 2048, 32, 1, 0, 2048, 32, 1)),
                                _mm_set_epi16(0, 32, 64, 32, 0, 32, 64, 32));
    return _mm_or_si128(_mm_mullo_epi16(q, _mm_set_epi16(0, 8, 4, 8, 0, 8, 4, 8)),
                        _mm_mulhi_epu16(q, _mm_set_epi16(0, 16384, 4096, 16384, 0, 16384, 4096, 16384)));
}
}  // namespace sse2
#endif

namespace scalar {
inline Endpoints endpoints_of(uint16_t c0, uint16_t c1) {
    Rgb a = unpack565(c0), b = unpack565(c1);
    return {{int16_t(a.r), int16_t(a.g), int16_t(a.b), 0, int16_t(b.r), int16_t(b.g), int16_t(b.b), 0}};
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline Endpoints endpoints_of(uint16_t c0, uint16_t c1) {
    Endpoints e;
    store(e.x, expand_codes(c0, c1));
    return e;
}
}  // namespace sse2
#endif

#if VOLTEX_BC_SSE2
namespace sse2 {
// fit_colour in 16-bit lanes, eight texels a register: squares by mullo (exact up to 255^2
// as unsigned), sums and the x4 for the key saturating. Exact whenever every texel's
// nearest distance is below 16384; returns false (and nothing else) where one is not.
// The palette of codes c0, c1 as colour_palette computes it, channel by channel in the low
// four lanes of r, g, b: entries c0, c1, (2c0 + c1)/3, (c0 + 2c1)/3 (a third as a multiply
// by 21846 >> 16, exact below 16384).
struct PaletteLanes {
    __m128i r, g, b;
};

inline PaletteLanes palette_lanes(uint16_t c0, uint16_t c1) {
    const __m128i X = expand_codes(c0, c1), Xs = _mm_shuffle_epi32(X, _MM_SHUFFLE(1, 0, 3, 2));
    const __m128i T = _mm_mulhi_epu16(_mm_add_epi16(_mm_add_epi16(X, X), _mm_add_epi16(Xs, _mm_set1_epi16(1))),
                                      _mm_set1_epi16(21846));  // thirds: (2e0 + e1)/3 | (2e1 + e0)/3
    const __m128i U = _mm_unpacklo_epi16(X, Xs);  // r0 r1 g0 g1 b0 b1 0 0
    const __m128i V = _mm_unpacklo_epi16(T, _mm_shuffle_epi32(T, _MM_SHUFFLE(1, 0, 3, 2)));
    const __m128i W = _mm_unpacklo_epi32(U, V);   // r0 r1 r2 r3 g0 g1 g2 g3
    return {W, _mm_shuffle_epi32(W, _MM_SHUFFLE(3, 2, 3, 2)), _mm_unpackhi_epi32(U, V)};
}

inline bool fit_colour16(const Block& blk, const PaletteLanes& p, Indices& ix, uint32_t& err) {
    const __m128i PR = p.r, PG = p.g, PB = p.b;
    const __m128i flip = _mm_set1_epi16(short(0x8000));  // unsigned order for min_epi16
    __m128i best[2];
    auto entry = [&]<int K>() {
        constexpr int s = K * 0x55;
        __m128i pr = _mm_shuffle_epi32(_mm_shufflelo_epi16(PR, s), 0);
        __m128i pg = _mm_shuffle_epi32(_mm_shufflelo_epi16(PG, s), 0);
        __m128i pb = _mm_shuffle_epi32(_mm_shufflelo_epi16(PB, s), 0);
        for (int h = 0; h < 2; ++h) {
            __m128i dr = _mm_sub_epi16(load(blk.r + 8 * h), pr);
            __m128i dg = _mm_sub_epi16(load(blk.g + 8 * h), pg);
            __m128i db = _mm_sub_epi16(load(blk.b + 8 * h), pb);
            __m128i d = _mm_adds_epu16(_mm_adds_epu16(_mm_mullo_epi16(dr, dr), _mm_mullo_epi16(dg, dg)),
                                       _mm_mullo_epi16(db, db));
            d = _mm_adds_epu16(d, d);
            d = _mm_adds_epu16(d, d);  // 4d, saturating at 0xFFFF
            __m128i key = _mm_xor_si128(_mm_or_si128(d, _mm_set1_epi16(K)), flip);
            best[h] = K ? _mm_min_epi16(best[h], key) : key;
        }
    };
    entry.template operator()<0>();
    entry.template operator()<1>();
    entry.template operator()<2>();
    entry.template operator()<3>();
    // A saturated minimum (flipped: 0x7FFC and up) means some texel is too far for 16 bits.
    const __m128i limit = _mm_set1_epi16(0x7FFB);
    if (_mm_movemask_epi8(_mm_or_si128(_mm_cmpgt_epi16(best[0], limit), _mm_cmpgt_epi16(best[1], limit))))
        return false;
    __m128i k0 = _mm_xor_si128(best[0], flip), k1 = _mm_xor_si128(best[1], flip);
    const __m128i three = _mm_set1_epi16(3), one = _mm_set1_epi16(1);
    store(ix.k, _mm_packus_epi16(_mm_and_si128(k0, three), _mm_and_si128(k1, three)));
    __m128i e = _mm_add_epi32(_mm_madd_epi16(_mm_srli_epi16(k0, 2), one),
                              _mm_madd_epi16(_mm_srli_epi16(k1, 2), one));
    err = uint32_t(hsum(e));
    return true;
}
}  // namespace sse2
#endif

// Exact nearest palette entry for every texel; returns the squared error. The SSE2 version
// first tries 16-bit lanes (fit_colour16); the 32-bit one keys each distance as 4*d + k,
// so that one float min per entry keeps distance and index together (keys stay below
// 2^24, so the floats are exact). Ties go to the lower entry in every version.
namespace scalar {
inline uint32_t fit_colour(const Block& blk, uint16_t c0, uint16_t c1, Indices& ix) {
    const ColourPalette p = colour_palette(c0, c1);
    uint32_t err = 0;
    for (int i = 0; i < 16; ++i) {
        uint32_t best = ~0u;
        for (uint32_t k = 0; k < 4; ++k) {
            int dr = blk.r[i] - p.r[k], dg = blk.g[i] - p.g[k], db = blk.b[i] - p.b[k];
            best = std::min(best, uint32_t(dr * dr + dg * dg + db * db) << 2 | k);
        }
        err += best >> 2;
        ix.k[i] = uint8_t(best & 3);
    }
    return err;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline uint32_t fit_colour(const Block& blk, uint16_t c0, uint16_t c1, Indices& ix) {
    const PaletteLanes p = palette_lanes(c0, c1);
    uint32_t err16;
    if (fit_colour16(blk, p, ix, err16)) return err16;
    const __m128i zero = _mm_setzero_si128();
    // Palette channels as 4 lanes each, broadcast per entry by shuffles (no scalar moves).
    const __m128i PR = p.r, PG = p.g, PB = p.b;
    __m128 best[4];
    auto entry = [&]<int K>() {
        constexpr int s = K * 0x55;
        __m128i pr = _mm_shuffle_epi32(_mm_shufflelo_epi16(PR, s), 0);
        __m128i pg = _mm_shuffle_epi32(_mm_shufflelo_epi16(PG, s), 0);
        __m128i pb = _mm_shuffle_epi32(_mm_shufflelo_epi16(PB, s), 0);
        const __m128i kk = _mm_set1_epi32(K);
        for (int h = 0; h < 2; ++h) {
            __m128i dr = _mm_sub_epi16(load(blk.r + 8 * h), pr);
            __m128i dg = _mm_sub_epi16(load(blk.g + 8 * h), pg);
            __m128i db = _mm_sub_epi16(load(blk.b + 8 * h), pb);
            __m128i lo = _mm_unpacklo_epi16(dr, dg), hi = _mm_unpackhi_epi16(dr, dg);
            __m128i blo = _mm_unpacklo_epi16(db, zero), bhi = _mm_unpackhi_epi16(db, zero);
            __m128i dlo = _mm_add_epi32(_mm_madd_epi16(lo, lo), _mm_madd_epi16(blo, blo));
            __m128i dhi = _mm_add_epi32(_mm_madd_epi16(hi, hi), _mm_madd_epi16(bhi, bhi));
            __m128 klo = _mm_cvtepi32_ps(_mm_or_si128(_mm_slli_epi32(dlo, 2), kk));
            __m128 khi = _mm_cvtepi32_ps(_mm_or_si128(_mm_slli_epi32(dhi, 2), kk));
            best[2 * h] = K ? _mm_min_ps(best[2 * h], klo) : klo;
            best[2 * h + 1] = K ? _mm_min_ps(best[2 * h + 1], khi) : khi;
        }
    };
    entry.template operator()<0>();
    entry.template operator()<1>();
    entry.template operator()<2>();
    entry.template operator()<3>();
    __m128i k0 = _mm_cvttps_epi32(best[0]), k1 = _mm_cvttps_epi32(best[1]);
    __m128i k2 = _mm_cvttps_epi32(best[2]), k3 = _mm_cvttps_epi32(best[3]);
    __m128i e = _mm_add_epi32(_mm_add_epi32(_mm_srli_epi32(k0, 2), _mm_srli_epi32(k1, 2)),
                              _mm_add_epi32(_mm_srli_epi32(k2, 2), _mm_srli_epi32(k3, 2)));
    const __m128i three = _mm_set1_epi32(3);
    __m128i i01 = _mm_packs_epi32(_mm_and_si128(k0, three), _mm_and_si128(k1, three));
    __m128i i23 = _mm_packs_epi32(_mm_and_si128(k2, three), _mm_and_si128(k3, three));
    store(ix.k, _mm_packus_epi16(i01, i23));
    return uint32_t(hsum(e));
}
}  // namespace sse2
#endif

// Indices by projection onto the line from endpoint 0 to 1: the nearest of four evenly
// spaced points. Cheaper than fit_colour and nearly always the same choice.
namespace scalar {
inline void project_colour(const Block& blk, const Endpoints& ep, Indices& ix) {
    // Position j = round(3t / len) along the line, t = dot(x - e0, e1 - e0), passes 1, 2, 3
    // where 6t >= len, 3len, 5len; positions 0, 1, 2, 3 are palette entries 0, 2, 3, 1.
    // With the direction scaled by 6 no division is needed, and all of it stays in
    // registers. (len = 0 makes every texel entry 1, the same colour as entry 0.)
    const int16_t* x = ep.x;
    int dx = x[4] - x[0], dy = x[5] - x[1], dz = x[6] - x[2];
    int len = dx * dx + dy * dy + dz * dz;
    int org = 6 * (x[0] * dx + x[1] * dy + x[2] * dz);
    for (int i = 0; i < 16; ++i) {
        int d = 6 * (blk.r[i] * dx + blk.g[i] * dy + blk.b[i] * dz) - org;
        int m1 = d >= len, m2 = d >= 3 * len, m3 = d >= 5 * len;
        ix.k[i] = uint8_t((m1 & ~m3) << 1 | m2);
    }
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline void project_colour(const Block& blk, const Endpoints& ep, Indices& ix) {
    // Position j = round(3t / len) along the line, t = dot(x - e0, e1 - e0), passes 1, 2, 3
    // where 6t >= len, 3len, 5len; positions 0, 1, 2, 3 are palette entries 0, 2, 3, 1.
    // With the direction scaled by 6 no division is needed, and all of it stays in
    // registers. (len = 0 makes every texel entry 1, the same colour as entry 0.)
    const __m128i zero = _mm_setzero_si128();
    __m128i X = load(ep.x);
    __m128i D = _mm_sub_epi16(_mm_shuffle_epi32(X, _MM_SHUFFLE(1, 0, 3, 2)), X);  // e1 - e0
    __m128i D6 = _mm_mullo_epi16(D, _mm_set1_epi16(6));
    __m128i wrg = _mm_shuffle_epi32(_mm_shufflelo_epi16(D6, _MM_SHUFFLE(1, 0, 1, 0)), 0);
    __m128i wb = _mm_shuffle_epi32(_mm_shufflelo_epi16(D6, _MM_SHUFFLE(3, 2, 3, 2)), 0);
    __m128i sq = _mm_madd_epi16(D, D), org = _mm_madd_epi16(X, D6);  // lanes 0 + 1 of each
    __m128i len = _mm_add_epi32(sq, _mm_shuffle_epi32(sq, _MM_SHUFFLE(2, 3, 0, 1)));
    org = _mm_add_epi32(org, _mm_shuffle_epi32(org, _MM_SHUFFLE(2, 3, 0, 1)));
    len = _mm_shuffle_epi32(len, 0), org = _mm_shuffle_epi32(org, 0);
    __m128i len2 = _mm_add_epi32(len, len);
    const __m128i c1 = _mm_sub_epi32(_mm_add_epi32(org, len), _mm_set1_epi32(1));
    const __m128i c2 = _mm_add_epi32(c1, len2), c3 = _mm_add_epi32(c2, len2);
    const __m128i one = _mm_set1_epi32(1), two = _mm_set1_epi32(2);
    __m128i idx[4];
    for (int h = 0; h < 2; ++h) {
        __m128i R = load(blk.r + 8 * h), G = load(blk.g + 8 * h), B = load(blk.b + 8 * h);
        __m128i dots[2] = {_mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi16(R, G), wrg),
                                         _mm_madd_epi16(_mm_unpacklo_epi16(B, zero), wb)),
                           _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi16(R, G), wrg),
                                         _mm_madd_epi16(_mm_unpackhi_epi16(B, zero), wb))};
        for (int q = 0; q < 2; ++q) {
            __m128i m1 = _mm_cmpgt_epi32(dots[q], c1), m2 = _mm_cmpgt_epi32(dots[q], c2);
            __m128i m3 = _mm_cmpgt_epi32(dots[q], c3);
            idx[2 * h + q] = _mm_or_si128(_mm_and_si128(_mm_andnot_si128(m3, m1), two),
                                          _mm_and_si128(m2, one));
        }
    }
    store(ix.k, _mm_packus_epi16(_mm_packs_epi32(idx[0], idx[1]),
                                 _mm_packs_epi32(idx[2], idx[3])));
}
}  // namespace sse2
#endif

// Channel sums and sums of products of the colours.
struct ColourSums {
    int s[3];                       // r, g, b
    int rr, gg, bb, rg, rb, gb;
};

namespace scalar {
inline ColourSums colour_sums(const Block& blk) {
    ColourSums m;
    m = {{0, 0, 0}, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 16; ++i) {
        int r = blk.r[i], g = blk.g[i], b = blk.b[i];
        m.s[0] += r, m.s[1] += g, m.s[2] += b;
        m.rr += r * r, m.gg += g * g, m.bb += b * b, m.rg += r * g, m.rb += r * b, m.gb += g * b;
    }
    return m;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline ColourSums colour_sums(const Block& blk) {
    ColourSums m;
    const __m128i one = _mm_set1_epi16(1);
    __m128i R0 = load(blk.r), R1 = load(blk.r + 8), G0 = load(blk.g), G1 = load(blk.g + 8);
    __m128i B0 = load(blk.b), B1 = load(blk.b + 8);
    auto dot = [](__m128i a0, __m128i b0, __m128i a1, __m128i b1) {
        return _mm_add_epi32(_mm_madd_epi16(a0, b0), _mm_madd_epi16(a1, b1));
    };
    alignas(16) int v[8];
    store(v, hsum4(_mm_madd_epi16(_mm_add_epi16(R0, R1), one),
                   _mm_madd_epi16(_mm_add_epi16(G0, G1), one),
                   _mm_madd_epi16(_mm_add_epi16(B0, B1), one), dot(R0, R0, R1, R1)));
    store(v + 4, hsum4(dot(G0, G0, G1, G1), dot(B0, B0, B1, B1), dot(R0, G0, R1, G1),
                       dot(R0, B0, R1, B1)));
    m.s[0] = v[0], m.s[1] = v[1], m.s[2] = v[2], m.rr = v[3];
    m.gg = v[4], m.bb = v[5], m.rg = v[6], m.rb = v[7];
    m.gb = hsum(dot(G0, B0, G1, B1));
    return m;
}
}  // namespace sse2
#endif

// Smallest and largest dot product of the colours with a direction.
namespace scalar {
inline void project_extremes(const Block& blk, const float u[3], float& tmin, float& tmax) {
    tmin = 1e30f, tmax = -1e30f;
    for (int i = 0; i < 16; ++i) {
        float t = (float(blk.r[i]) * u[0] + float(blk.g[i]) * u[1]) + float(blk.b[i]) * u[2];
        tmin = std::min(tmin, t), tmax = std::max(tmax, t);
    }
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline void project_extremes(const Block& blk, const float u[3], float& tmin, float& tmax) {
    const __m128i zero = _mm_setzero_si128();
    const __m128 ur = _mm_set1_ps(u[0]), ug = _mm_set1_ps(u[1]), ub = _mm_set1_ps(u[2]);
    __m128 lo = _mm_set1_ps(1e30f), hi = _mm_set1_ps(-1e30f);
    for (int h = 0; h < 2; ++h) {
        __m128i R = load(blk.r + 8 * h), G = load(blk.g + 8 * h), B = load(blk.b + 8 * h);
        for (int q = 0; q < 2; ++q) {
            __m128 r = _mm_cvtepi32_ps(q ? _mm_unpackhi_epi16(R, zero) : _mm_unpacklo_epi16(R, zero));
            __m128 g = _mm_cvtepi32_ps(q ? _mm_unpackhi_epi16(G, zero) : _mm_unpacklo_epi16(G, zero));
            __m128 b = _mm_cvtepi32_ps(q ? _mm_unpackhi_epi16(B, zero) : _mm_unpacklo_epi16(B, zero));
            __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r, ur), _mm_mul_ps(g, ug)), _mm_mul_ps(b, ub));
            lo = _mm_min_ps(lo, t), hi = _mm_max_ps(hi, t);
        }
    }
    lo = _mm_min_ps(lo, _mm_shuffle_ps(lo, lo, _MM_SHUFFLE(1, 0, 3, 2)));
    hi = _mm_max_ps(hi, _mm_shuffle_ps(hi, hi, _MM_SHUFFLE(1, 0, 3, 2)));
    lo = _mm_min_ps(lo, _mm_shuffle_ps(lo, lo, _MM_SHUFFLE(2, 3, 0, 1)));
    hi = _mm_max_ps(hi, _mm_shuffle_ps(hi, hi, _MM_SHUFFLE(2, 3, 0, 1)));
    tmin = _mm_cvtss_f32(lo), tmax = _mm_cvtss_f32(hi);
}
}  // namespace sse2
#endif

// Weight of endpoint 0 for each colour index, in thirds: entries c0, c1, (2c0+c1)/3, ...
constexpr int kColourWeight[4] = {3, 0, 2, 1};

// Sums for the least-squares endpoints: sum w, sum w^2, sum w*x per channel, with w the
// weight of endpoint 0 (in thirds) of each texel's index.
struct ColourMoments {
    int w, ww, wx[3], x[3];  // x: plain channel sums
};

namespace scalar {
inline ColourMoments colour_moments(const Block& blk, const Indices& ix) {
    ColourMoments m;
    m = {0, 0, {0, 0, 0}, {0, 0, 0}};
    for (int i = 0; i < 16; ++i) {
        int w = kColourWeight[ix.k[i]];
        m.w += w, m.ww += w * w;
        m.wx[0] += w * blk.r[i], m.wx[1] += w * blk.g[i], m.wx[2] += w * blk.b[i];
        m.x[0] += blk.r[i], m.x[1] += blk.g[i], m.x[2] += blk.b[i];
    }
    return m;
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline ColourMoments colour_moments(const Block& blk, const Indices& ix) {
    ColourMoments m;
    // Weight of index k (bits k1 k0): bit 1 = !k0, bit 0 = !(k0 ^ k1); byte-wise logic.
    const __m128i one = _mm_set1_epi8(1), zero = _mm_setzero_si128();
    __m128i k = load(ix.k);
    __m128i nk = _mm_xor_si128(k, _mm_set1_epi8(-1));
    __m128i w = _mm_or_si128(_mm_slli_epi16(_mm_and_si128(nk, one), 1),
                             _mm_and_si128(_mm_xor_si128(nk, _mm_srli_epi16(k, 1)), one));
    __m128i w0 = _mm_unpacklo_epi8(w, zero), w1 = _mm_unpackhi_epi8(w, zero);
    auto dot = [&](const int16_t* x) {
        return _mm_add_epi32(_mm_madd_epi16(w0, load(x)), _mm_madd_epi16(w1, load(x + 8)));
    };
    auto sum = [&](const int16_t* x) {
        return _mm_madd_epi16(_mm_add_epi16(load(x), load(x + 8)), _mm_set1_epi16(1));
    };
    alignas(16) int v[8];
    store(v, hsum4(_mm_add_epi32(_mm_madd_epi16(w0, w0), _mm_madd_epi16(w1, w1)), dot(blk.r),
                   dot(blk.g), dot(blk.b)));
    store(v + 4, hsum4(sum(blk.r), sum(blk.g), sum(blk.b), zero));
    m.w = byte_sum(w), m.ww = v[0], m.wx[0] = v[1], m.wx[1] = v[2], m.wx[2] = v[3];
    m.x[0] = v[4], m.x[1] = v[5], m.x[2] = v[6];
    return m;
}
}  // namespace sse2
#endif

// Which channels to flip so that the box diagonal follows the colours: the channel of the
// largest extent is the reference, and another channel flips where its covariance with it
// (about the centre of the box) is negative. Bit c set: flip channel c.
//
// kFlips[reference][signs], reference 0 = green, 1 = red, 2 = blue; signs bit 0: rg < 0,
// bit 1: rb < 0, bit 2: gb < 0. A table, because the reference channel is data a branch
// predictor cannot learn.
constexpr uint8_t kFlips[3][8] = {
    {0, 1, 0, 1, 4, 5, 4, 5},  // green: r flips with rg, b with gb
    {0, 2, 4, 6, 0, 2, 4, 6},  // red: g flips with rg, b with rb
    {0, 0, 1, 1, 2, 2, 3, 3},  // blue: r flips with rb, g with gb
};

// Signs of the colour covariances about the box centre: bit 0 rg < 0, bit 1 rb < 0,
// bit 2 gb < 0.
namespace scalar {
inline int covariance_signs(const Block& blk) {
    int cr = (blk.lo[0] + blk.hi[0] + 1) >> 1, cg = (blk.lo[1] + blk.hi[1] + 1) >> 1;
    int cb = (blk.lo[2] + blk.hi[2] + 1) >> 1;
    int rg = 0, rb = 0, gb = 0;
    for (int i = 0; i < 16; ++i) {
        int r = blk.r[i] - cr, g = blk.g[i] - cg, b = blk.b[i] - cb;
        rg += r * g, rb += r * b, gb += g * b;
    }
    return (rg < 0 ? 1 : 0) | (rb < 0 ? 2 : 0) | (gb < 0 ? 4 : 0);
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline int covariance_signs(const Block& blk) {
    // Box centre (lo + hi + 1) >> 1 per channel, which is what avg_epu8 computes.
    const __m128i lh = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(blk.lo));
    const __m128i centre = _mm_unpacklo_epi8(_mm_avg_epu8(lh, _mm_srli_si128(lh, 4)), _mm_setzero_si128());
    const __m128i cr = _mm_shuffle_epi32(_mm_shufflelo_epi16(centre, 0x00), 0);
    const __m128i cg = _mm_shuffle_epi32(_mm_shufflelo_epi16(centre, 0x55), 0);
    const __m128i cb = _mm_shuffle_epi32(_mm_shufflelo_epi16(centre, 0xAA), 0);
    __m128i vrg = _mm_setzero_si128(), vrb = vrg, vgb = vrg;
    for (int h = 0; h < 2; ++h) {
        __m128i r = _mm_sub_epi16(load(blk.r + 8 * h), cr);
        __m128i g = _mm_sub_epi16(load(blk.g + 8 * h), cg);
        __m128i b = _mm_sub_epi16(load(blk.b + 8 * h), cb);
        vrg = _mm_add_epi32(vrg, _mm_madd_epi16(r, g));
        vrb = _mm_add_epi32(vrb, _mm_madd_epi16(r, b));
        vgb = _mm_add_epi32(vgb, _mm_madd_epi16(g, b));
    }
    __m128i sums = hsum4(vrg, vrb, vgb, _mm_setzero_si128());
    return _mm_movemask_ps(_mm_castsi128_ps(sums)) & 7;
}
}  // namespace sse2
#endif

inline int diagonal_flips(const Block& blk) {
    const int signs = simd::covariance_signs(blk);
    int er = blk.hi[0] - blk.lo[0], eg = blk.hi[1] - blk.lo[1], eb = blk.hi[2] - blk.lo[2];
    int g_ref = (eg >= er) & (eg >= eb), r_ref = er >= eb;
    return kFlips[(g_ref ^ 1) * (2 - r_ref)][signs];
}

#if VOLTEX_BC_SSE2
namespace sse2 {
// The lanes of an endpoint pair (r0 g0 b0 0 r1 g1 b1 0) that a flip mask swaps.
struct FlipMasks {
    alignas(16) int16_t m[8][8];
};
constexpr FlipMasks make_flip_masks() {
    FlipMasks f{};
    for (int flips = 0; flips < 8; ++flips)
        for (int c = 0; c < 3; ++c)
            f.m[flips][c] = f.m[flips][c + 4] = int16_t(flips >> c & 1 ? -1 : 0);
    return f;
}
constexpr FlipMasks kFlipMasks = make_flip_masks();
}  // namespace sse2
#endif

// The box of the block's colours inset by 1/16 of its extent on each side, with the
// channels of `flips` swapped: nearest codes and their expansion.
namespace scalar {
inline void box_codes(const Block& blk, int flips, uint16_t& c0, uint16_t& c1, Endpoints& ep) {
    int e0[3], e1[3];
    for (int k = 0; k < 3; ++k) {
        int inset = (blk.hi[k] - blk.lo[k]) >> 4;
        e0[k] = blk.hi[k] - inset, e1[k] = blk.lo[k] + inset;
    }
    const Tables& t = kTables;  // the upper corner rounds ties down, the lower one up
    int q0[3] = {t.quant5[e0[0]], t.quant6[e0[1]], t.quant5[e0[2]]};
    int q1[3] = {t.quant5_up[e1[0]], t.quant6_up[e1[1]], t.quant5_up[e1[2]]};
    for (int k = 0; k < 3; ++k)
        if (flips >> k & 1) std::swap(q0[k], q1[k]);
    c0 = pack565(q0[0], q0[1], q0[2]);
    c1 = pack565(q1[0], q1[1], q1[2]);
    ep = endpoints_of(c0, c1);
}
}  // namespace scalar
#if VOLTEX_BC_SSE2
namespace sse2 {
inline void box_codes(const Block& blk, int flips, uint16_t& c0, uint16_t& c1, Endpoints& ep) {
    // Box, inset, nearest codes, diagonal and their expansion in one register:
    // q5 = (31x + 131) >> 8 and q6 = (63x + 129) >> 8 are the nearest codes after
    // expansion for every 8-bit x with ties down, (31x + 155) >> 8 and (63x + 189) >> 8
    // with ties up: the same as the tables the scalar version reads.
    const __m128i zero = _mm_setzero_si128();
    __m128i lh = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(blk.lo)), zero);
    __m128i L = _mm_unpacklo_epi64(lh, lh), H = _mm_unpackhi_epi64(lh, lh);
    __m128i I = _mm_srli_epi16(_mm_sub_epi16(H, L), 4);
    __m128i E = _mm_unpacklo_epi64(_mm_sub_epi16(H, I), _mm_add_epi16(L, I));
    __m128i Q = _mm_srli_epi16(_mm_add_epi16(_mm_mullo_epi16(E, _mm_set_epi16(0, 31, 63, 31, 0, 31, 63, 31)),
                                             _mm_set_epi16(0, 155, 189, 155, 0, 131, 129, 131)), 8);
    __m128i m = load(kFlipMasks.m[flips]);
    Q = _mm_or_si128(_mm_and_si128(m, _mm_shuffle_epi32(Q, _MM_SHUFFLE(1, 0, 3, 2))), _mm_andnot_si128(m, Q));
    __m128i X = _mm_or_si128(_mm_mullo_epi16(Q, _mm_set_epi16(0, 8, 4, 8, 0, 8, 4, 8)),
                             _mm_mulhi_epu16(Q, _mm_set_epi16(0, 16384, 4096, 16384, 0, 16384, 4096, 16384)));
    store(ep.x, X);
    __m128i codes = _mm_madd_epi16(Q, _mm_set_epi16(0, 1, 32, 2048, 0, 1, 32, 2048));
    codes = _mm_add_epi32(codes, _mm_srli_epi64(codes, 32));
    c0 = uint16_t(_mm_cvtsi128_si32(codes));
    c1 = uint16_t(_mm_cvtsi128_si32(_mm_srli_si128(codes, 8)));
}
}  // namespace sse2
#endif

// The inset box with its diagonal: codes and their expansion.
// find_diagonal = false takes the main diagonal (min, min, min) - (max, max, max).
inline void box_endpoints(const Block& blk, uint16_t& c0, uint16_t& c1, Endpoints& ep, bool find_diagonal = true) {
    simd::box_codes(blk, find_diagonal ? diagonal_flips(blk) : 0, c0, c1, ep);
}

}  // namespace voltex::bc

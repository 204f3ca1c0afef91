// BC3 encoder and decoder. See bc3_block.h for the block layout.
//
// Colour and alpha halves are independent, so each is fitted on its own against plain
// squared error. Three quality levels:
//   fast      colour: bounding box inset by 1/16, diagonal from the signs of the channel
//             covariances (boxes over 32 levels wide), nearest 565 codes, indices by
//             projection; boxes narrower than two 565 steps take the single-colour
//             endpoints of their centre.
//             alpha: min/max in the mode with the finer steps; 8-value indices by
//             projection, 6-value ones by exact fit.
//   balanced  colour: the inset box of fast -> projected indices -> least-squares
//             endpoints -> nearest codes -> projected indices; where they end up
//             within two codes per channel, exact fits decide between them and the
//             single-colour endpoints of the mean. alpha: min/max in both modes
//             (exact fits), the better one.
//   best      colour: the better of principal-axis (power iteration on the covariance)
//             and inset-box endpoints, least squares
//             with exact fits while it improves, the single-colour alternative, then for
//             fixed indices the optimal codes in a +-1 window per channel (the error is
//             separable then) with re-fits, then a +-1 descent on the six codes with exact
//             re-fits. alpha: balanced, then least squares while it improves and a
//             +-1 descent on the endpoints.
// Blocks that are all zero, constant, or constant in one half take exact fast paths.
//
// The round counts were measured on classified MRI brain and CT engine volumes: more power
// iterations, least-squares or descent rounds each changed PSNR by less than 0.05 dB.
//
// Hot kernels have SSE2 versions (baseline on x86-64, behind __SSE2__) and portable scalar
// versions that produce the same bytes. Define VOLTEX_BC3_SCALAR to force the latter.
#include "codec/bc3_block.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>

#if defined(__SSE2__) && !defined(VOLTEX_BC3_SCALAR)
#include <emmintrin.h>
#define VOLTEX_BC3_SSE2 1
#else
#define VOLTEX_BC3_SSE2 0
#endif

namespace voltex {
namespace {

// ---------------------------------------------------------------------------------------
// Decoder arithmetic, shared by the decoder and by every error estimate of the encoder.

constexpr int expand5(int v) { return (v << 3) | (v >> 2); }  // 5 -> 8 bits by replication
constexpr int expand6(int v) { return (v << 2) | (v >> 4); }  // 6 -> 8 bits

// Nearest integers to the exact interpolants of the specification.
constexpr int third(int a, int b) { return (2 * a + b + 1) / 3; }  // (2a + b) / 3
constexpr int seventh(int a, int b, int i) { return ((7 - i) * a + i * b + 3) / 7; }
constexpr int fifth(int a, int b, int i) { return ((5 - i) * a + i * b + 2) / 5; }

// The 8 alpha values of endpoints a0, a1; their order selects the mode.
inline void alpha_palette(int a0, int a1, uint8_t p[8]) {
    p[0] = uint8_t(a0);
    p[1] = uint8_t(a1);
    if (a0 > a1) {
        for (int i = 1; i <= 6; ++i) p[i + 1] = uint8_t(seventh(a0, a1, i));
    } else {
        for (int i = 1; i <= 4; ++i) p[i + 1] = uint8_t(fifth(a0, a1, i));
        p[6] = 0;
        p[7] = 255;
    }
}

struct Rgb {
    int r, g, b;
};

inline Rgb unpack565(uint16_t c) {
    return {expand5(c >> 11), expand6((c >> 5) & 63), expand5(c & 31)};
}

inline uint16_t pack565(int r, int g, int b) { return uint16_t((r << 11) | (g << 5) | b); }

struct ColourPalette {
    int16_t r[4], g[4], b[4];
};

inline ColourPalette colour_palette(uint16_t c0, uint16_t c1) {
    Rgb x = unpack565(c0), y = unpack565(c1);
    return {{int16_t(x.r), int16_t(y.r), int16_t(third(x.r, y.r)), int16_t(third(y.r, x.r))},
            {int16_t(x.g), int16_t(y.g), int16_t(third(x.g, y.g)), int16_t(third(y.g, x.g))},
            {int16_t(x.b), int16_t(y.b), int16_t(third(x.b, y.b)), int16_t(third(y.b, x.b))}};
}

// ---------------------------------------------------------------------------------------
// Tables, built at compile time.

template <int Bits>
constexpr int expand_bits(int v) {
    return Bits == 5 ? expand5(v) : expand6(v);
}

struct Tables {
    // Nearest 5- / 6-bit code of each 8-bit value, measured after expansion.
    uint8_t quant5[256], quant6[256];
    // The same in half steps: entry i is the nearest code to i / 2, for real endpoints.
    uint8_t half5[511], half6[511];
    // "Optimal single colour": for each 8-bit value, the codes (e0, e1) whose interpolant
    // (2*e0 + e1)/3 decodes closest to it. Among equally close pairs the narrowest wins, so
    // that decoders which round the interpolant differently stay close. A constant block
    // uses index 2 for every texel, so the three channels share one index.
    uint8_t single5[256][2], single6[256][2];
};

template <int Bits>
constexpr void fill_channel_tables(uint8_t quant[256], uint8_t half[511], uint8_t single[256][2]) {
    constexpr int n = 1 << Bits, none = 1 << 30;
    for (int v = 0; v < 511; ++v) {  // in half steps
        int best = 0;
        for (int q = 1; q < n; ++q) {
            int d = 2 * expand_bits<Bits>(q) - v, db = 2 * expand_bits<Bits>(best) - v;
            if (d * d < db * db) best = q;
        }
        half[v] = uint8_t(best);
        if (v % 2 == 0) quant[v / 2] = uint8_t(best);
    }
    // Every code pair once: the narrowest pair that decodes to each value...
    int span[256] = {};
    uint8_t pair[256][2] = {};
    for (int v = 0; v < 256; ++v) span[v] = none;
    for (int e0 = 0; e0 < n; ++e0) {
        for (int e1 = 0; e1 < n; ++e1) {
            int x0 = expand_bits<Bits>(e0), x1 = expand_bits<Bits>(e1);
            int v = third(x0, x1), s = x0 > x1 ? x0 - x1 : x1 - x0;
            if (s < span[v]) span[v] = s, pair[v][0] = uint8_t(e0), pair[v][1] = uint8_t(e1);
        }
    }
    // ...and for a value that no pair reaches, the pair of the nearest value one reaches.
    for (int v = 0; v < 256; ++v) {
        for (int d = 0; d < 256; ++d) {
            int lo = v - d >= 0 && span[v - d] < none ? v - d : -1;
            int hi = v + d < 256 && span[v + d] < none ? v + d : -1;
            if (lo < 0 && hi < 0) continue;
            int u = lo < 0 ? hi : hi < 0 ? lo : span[hi] < span[lo] ? hi : lo;
            single[v][0] = pair[u][0], single[v][1] = pair[u][1];
            break;
        }
    }
}

constexpr Tables make_tables() {
    Tables t{};
    fill_channel_tables<5>(t.quant5, t.half5, t.single5);
    fill_channel_tables<6>(t.quant6, t.half6, t.single6);
    return t;
}

constexpr Tables kTables = make_tables();

// Real value (clamped to [0, 255]) in half steps, rounded: an index of the half tables.
inline int half_steps(float x) { return int(std::clamp(x, 0.0f, 255.0f) * 2.0f + 0.5f); }

// Nearest 565 codes of a real colour (to a quarter step).
inline uint16_t quantise565(const float e[3]) {
    const Tables& t = kTables;
    return pack565(t.half5[half_steps(e[0])], t.half6[half_steps(e[1])], t.half5[half_steps(e[2])]);
}

// ---------------------------------------------------------------------------------------
// A block in channel planes, and per-texel indices: what the kernels work on.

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

#if VOLTEX_BC3_SSE2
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
#endif

#if VOLTEX_BC3_SSE2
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
#endif

inline Endpoints endpoints_of(uint16_t c0, uint16_t c1) {
#if VOLTEX_BC3_SSE2
    Endpoints e;
    store(e.x, expand_codes(c0, c1));
    return e;
#else
    Rgb a = unpack565(c0), b = unpack565(c1);
    return {{int16_t(a.r), int16_t(a.g), int16_t(a.b), 0, int16_t(b.r), int16_t(b.g), int16_t(b.b), 0}};
#endif
}

#if VOLTEX_BC3_SSE2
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
#endif

inline void load_block(const uint8_t* rgba, Block& blk) {
#if VOLTEX_BC3_SSE2
    const __m128i* s = reinterpret_cast<const __m128i*>(rgba);
    load_block(_mm_loadu_si128(s), _mm_loadu_si128(s + 1), _mm_loadu_si128(s + 2), _mm_loadu_si128(s + 3), blk);
#else
    for (int c = 0; c < 4; ++c) blk.lo[c] = 255, blk.hi[c] = 0;
    for (int i = 0; i < 16; ++i) {
        blk.r[i] = rgba[4 * i], blk.g[i] = rgba[4 * i + 1], blk.b[i] = rgba[4 * i + 2];
        blk.a[i] = rgba[4 * i + 3];
        for (int c = 0; c < 4; ++c) {
            blk.lo[c] = std::min(blk.lo[c], rgba[4 * i + c]);
            blk.hi[c] = std::max(blk.hi[c], rgba[4 * i + c]);
        }
    }
#endif
}

// ---------------------------------------------------------------------------------------
// Index packing: one index per byte in texel order -> the bit field of the block.

inline uint32_t pack2(const Indices& ix) {
#if VOLTEX_BC3_SSE2
    // Fold neighbouring lanes together until each 64-bit half holds 8 indices.
    __m128i v = load(ix.k);
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi16(0x00FF)), _mm_srli_epi16(v, 6));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi32(0xFFFF)), _mm_srli_epi32(v, 12));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set_epi32(0, -1, 0, -1)), _mm_srli_epi64(v, 24));
    uint32_t lo = uint32_t(_mm_cvtsi128_si32(v)) & 0xFFFF;
    uint32_t hi = uint32_t(_mm_cvtsi128_si32(_mm_srli_si128(v, 8))) & 0xFFFF;
    return lo | hi << 16;
#else
    uint32_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint32_t(ix.k[i]) << (2 * i);
    return bits;
#endif
}

inline uint64_t pack3(const Indices& ix) {
#if VOLTEX_BC3_SSE2
    __m128i v = load(ix.k);
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi16(0x00FF)), _mm_srli_epi16(v, 5));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set1_epi32(0xFFFF)), _mm_srli_epi32(v, 10));
    v = _mm_or_si128(_mm_and_si128(v, _mm_set_epi32(0, -1, 0, -1)), _mm_srli_epi64(v, 20));
    uint64_t lo = uint32_t(_mm_cvtsi128_si32(v)) & 0xFFFFFF;
    uint64_t hi = uint32_t(_mm_cvtsi128_si32(_mm_srli_si128(v, 8))) & 0xFFFFFF;
    return lo | hi << 24;
#else
    uint64_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint64_t(ix.k[i]) << (3 * i);
    return bits;
#endif
}

// ---------------------------------------------------------------------------------------
// Colour kernels.

#if VOLTEX_BC3_SSE2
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

bool fit_colour16(const Block& blk, const PaletteLanes& p, Indices& ix, uint32_t& err) {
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
#endif

// Exact nearest palette entry for every texel; returns the squared error. The SSE2 version
// first tries 16-bit lanes (fit_colour16); the 32-bit one keys each distance as 4*d + k,
// so that one float min per entry keeps distance and index together (keys stay below
// 2^24, so the floats are exact). Ties go to the lower entry in every version.
uint32_t fit_colour(const Block& blk, uint16_t c0, uint16_t c1, Indices& ix) {
#if VOLTEX_BC3_SSE2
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
#else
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
#endif
}

// Indices by projection onto the line from endpoint 0 to 1: the nearest of four evenly
// spaced points. Cheaper than fit_colour and nearly always the same choice.
void project_colour(const Block& blk, const Endpoints& ep, Indices& ix) {
    // Position j = round(3t / len) along the line, t = dot(x - e0, e1 - e0), passes 1, 2, 3
    // where 6t >= len, 3len, 5len; positions 0, 1, 2, 3 are palette entries 0, 2, 3, 1.
    // With the direction scaled by 6 no division is needed, and all of it stays in
    // registers. (len = 0 makes every texel entry 1, the same colour as entry 0.)
#if VOLTEX_BC3_SSE2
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
#else
    const int16_t* x = ep.x;
    int dx = x[4] - x[0], dy = x[5] - x[1], dz = x[6] - x[2];
    int len = dx * dx + dy * dy + dz * dz;
    int org = 6 * (x[0] * dx + x[1] * dy + x[2] * dz);
    for (int i = 0; i < 16; ++i) {
        int d = 6 * (blk.r[i] * dx + blk.g[i] * dy + blk.b[i] * dz) - org;
        int m1 = d >= len, m2 = d >= 3 * len, m3 = d >= 5 * len;
        ix.k[i] = uint8_t((m1 & ~m3) << 1 | m2);
    }
#endif
}

// Channel sums and sums of products of the colours.
struct ColourSums {
    int s[3];                       // r, g, b
    int rr, gg, bb, rg, rb, gb;
};

ColourSums colour_sums(const Block& blk) {
    ColourSums m;
#if VOLTEX_BC3_SSE2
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
#else
    m = {{0, 0, 0}, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 16; ++i) {
        int r = blk.r[i], g = blk.g[i], b = blk.b[i];
        m.s[0] += r, m.s[1] += g, m.s[2] += b;
        m.rr += r * r, m.gg += g * g, m.bb += b * b, m.rg += r * g, m.rb += r * b, m.gb += g * b;
    }
#endif
    return m;
}

// Smallest and largest dot product of the colours with a direction.
void project_extremes(const Block& blk, const float u[3], float& tmin, float& tmax) {
#if VOLTEX_BC3_SSE2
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
#else
    tmin = 1e30f, tmax = -1e30f;
    for (int i = 0; i < 16; ++i) {
        float t = (float(blk.r[i]) * u[0] + float(blk.g[i]) * u[1]) + float(blk.b[i]) * u[2];
        tmin = std::min(tmin, t), tmax = std::max(tmax, t);
    }
#endif
}

// Weight of endpoint 0 for each colour index, in thirds: entries c0, c1, (2c0+c1)/3, ...
constexpr int kColourWeight[4] = {3, 0, 2, 1};

// Sums for the least-squares endpoints: sum w, sum w^2, sum w*x per channel, with w the
// weight of endpoint 0 (in thirds) of each texel's index.
struct ColourMoments {
    int w, ww, wx[3], x[3];  // x: plain channel sums
};

ColourMoments colour_moments(const Block& blk, const Indices& ix) {
    ColourMoments m;
#if VOLTEX_BC3_SSE2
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
#else
    m = {0, 0, {0, 0, 0}, {0, 0, 0}};
    for (int i = 0; i < 16; ++i) {
        int w = kColourWeight[ix.k[i]];
        m.w += w, m.ww += w * w;
        m.wx[0] += w * blk.r[i], m.wx[1] += w * blk.g[i], m.wx[2] += w * blk.b[i];
        m.x[0] += blk.r[i], m.x[1] += blk.g[i], m.x[2] += blk.b[i];
    }
#endif
    return m;
}

// ---------------------------------------------------------------------------------------
// Alpha kernels.

// Exact nearest palette entry for every texel's alpha, for the range [lo, hi] in 8-value
// mode (Six = false, stored as a0 = hi > a1 = lo) or 6-value mode (a0 = lo <= a1 = hi);
// returns the squared error. Both palettes sorted ascending are evenly spaced runs:
//   8-value: lo + j*(hi-lo)/7, j = 0..7            (entries 1, 7, 6, 5, 4, 3, 2, 0)
//   6-value: 0, lo + j*(hi-lo)/5 for j = 0..5, 255 (entries 6, 0, 2, 3, 4, 5, 1, 7)
// so the rank of a texel is the number of midpoints between neighbours below it: seven
// byte compares for 16 texels. The value of a rank comes back by the same arithmetic.
template <bool Six, bool WantError = true>
uint32_t fit_alpha(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    // base + rank*d, divided by the steps: the decoder's rounding of the exact values.
    const int base = Six ? 5 * lo + 2 : 7 * lo + 3;
#if VOLTEX_BC3_SSE2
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
#else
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
#endif
}

// Fast 8-value indices for the range [lo, hi] (lo < hi, lo the minimum alpha): each
// texel's position 7(a - lo)/d rounded, as (14(a - lo) + d) / 2d by a 16-bit multiply with
// the reciprocal rounded up (at most 0.06 of a step high). It ranks against the exact
// positions, not the decoder's rounded entries, so near a tie it may take the neighbour
// of the nearest entry (fit_alpha); for a third of the instructions, and fast's PSNR on
// the MRI brain did not move (41.34 dB).
void project_alpha8(const uint8_t a[16], int lo, int hi, Indices& ix) {
    const int d = hi - lo;
    const uint32_t recip = 65536u / uint32_t(2 * d) + 1;  // t * recip < 2^27 for t < 3826
#if VOLTEX_BC3_SSE2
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
#else
    for (int i = 0; i < 16; ++i) {
        uint32_t t = uint32_t(14 * (a[i] - lo) + d);
        int k = (8 - int((t * recip) >> 16)) & 7;
        ix.k[i] = uint8_t(k < 2 ? k ^ 1 : k);
    }
#endif
}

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

AlphaMoments alpha_moments(const uint8_t a[16], const Indices& ix, bool six) {
    AlphaMoments m;
#if VOLTEX_BC3_SSE2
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
#else
    m = {0, 0, 0, 0, 0};
    for (int i = 0; i < 16; ++i) {
        int kk = ix.k[i];
        if (six && kk >= 6) continue;
        int w = six ? kAlphaWeight6[kk] : kAlphaWeight8[kk];
        m.n += 1, m.x += a[i], m.w += w, m.ww += w * w, m.wx += w * a[i];
    }
#endif
    return m;
}

// ---------------------------------------------------------------------------------------
// Block output.

// One little-endian 64-bit store per half.
inline void put64(uint8_t* p, uint64_t v) {
    uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));  // a single store once optimised
    std::memcpy(p, b, 8);
}

inline void write_alpha(uint8_t* out, int a0, int a1, uint64_t idx) {
    put64(out, uint64_t(a0) | uint64_t(a1) << 8 | idx << 16);
}

inline void write_colour(uint8_t* out, uint16_t c0, uint16_t c1, uint32_t idx) {
    put64(out, uint64_t(c0) | uint64_t(c1) << 16 | uint64_t(idx) << 32);
}

// ---------------------------------------------------------------------------------------
// Alpha encoding.

struct AlphaFit {
    int a0 = 0, a1 = 0;
    uint32_t err = ~0u;
    Indices ix{};
};

// Tries the range [lo, hi] in 8-value (six = false) or 6-value mode and keeps it in `best`
// if better. Both modes are symmetric in their endpoints, so only the range matters; the
// order in which a0 and a1 are stored selects the mode.
inline void try_alpha(const uint8_t a[16], int lo, int hi, bool six, AlphaFit& best) {
    lo = std::clamp(lo, 0, 255), hi = std::clamp(hi, 0, 255);
    if (lo > hi) std::swap(lo, hi);
    if (!six && lo == hi) {  // 8-value mode needs a0 > a1
        if (hi < 255) ++hi;
        else --lo;
    }
    int a0 = six ? lo : hi, a1 = six ? hi : lo;
    Indices ix;
    uint32_t err = six ? fit_alpha<true>(a, lo, hi, ix) : fit_alpha<false>(a, lo, hi, ix);
    if (err < best.err) best.a0 = a0, best.a1 = a1, best.err = err, best.ix = ix;
}

// Minimum and maximum of the alphas other than 0 and 255 (lo > hi: there are none).
inline void inner_alpha_range(const uint8_t a[16], int& lo, int& hi) {
#if VOLTEX_BC3_SSE2
    __m128i v = load(a);
    __m128i is0 = _mm_cmpeq_epi8(v, _mm_setzero_si128());
    __m128i is255 = _mm_cmpeq_epi8(v, _mm_set1_epi8(-1));
    __m128i l = _mm_or_si128(v, is0), h = _mm_andnot_si128(is255, v);  // 0 -> 255, 255 -> 0
    l = _mm_min_epu8(l, _mm_srli_si128(l, 8)), h = _mm_max_epu8(h, _mm_srli_si128(h, 8));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 4)), h = _mm_max_epu8(h, _mm_srli_si128(h, 4));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 2)), h = _mm_max_epu8(h, _mm_srli_si128(h, 2));
    l = _mm_min_epu8(l, _mm_srli_si128(l, 1)), h = _mm_max_epu8(h, _mm_srli_si128(h, 1));
    lo = _mm_cvtsi128_si32(l) & 0xFF, hi = _mm_cvtsi128_si32(h) & 0xFF;
#else
    lo = 255, hi = 0;
    for (int i = 0; i < 16; ++i) {
        int v = a[i];
        if (v != 0 && v != 255) lo = std::min(lo, v), hi = std::max(hi, v);
    }
#endif
}

// Least-squares endpoints of the mode of `fit` for its indices: minimises
// sum (x - (w*a0 + (1-w)*a1))^2 over the texels on endpoint or interpolated entries.
bool alpha_least_squares(const uint8_t a[16], const AlphaFit& fit, int& lo, int& hi) {
    bool six = fit.a0 <= fit.a1;
    int s = six ? 5 : 7;
    AlphaMoments m = alpha_moments(a, fit.ix, six);
    // Normal equations with weights w and s - w, in steps.
    int aa = m.ww, ab = s * m.w - m.ww, bb = s * s * m.n - 2 * s * m.w + m.ww;
    int xa = m.wx, xb = s * m.x - m.wx;
    int det = aa * bb - ab * ab;
    if (det == 0) return false;
    float f = float(s) / float(det);
    float e0 = float(bb * xa - ab * xb) * f, e1 = float(aa * xb - ab * xa) * f;
    int q0 = int(std::clamp(e0, 0.0f, 255.0f) + 0.5f), q1 = int(std::clamp(e1, 0.0f, 255.0f) + 0.5f);
    lo = std::min(q0, q1), hi = std::max(q0, q1);
    return true;
}

// Least-squares rounds within the mode of `best` while they improve.
void refine_alpha(const uint8_t a[16], AlphaFit& best, int rounds) {
    for (int r = 0; r < rounds && best.err > 0; ++r) {
        int lo, hi;
        if (!alpha_least_squares(a, best, lo, hi)) return;
        uint32_t before = best.err;
        try_alpha(a, lo, hi, best.a0 <= best.a1, best);
        if (best.err >= before) return;
    }
}

// +-1 descent on the range of `best` within its mode, with exact re-fits: each endpoint
// alone, then widening and narrowing. (Shifting both did not pay for its fits.)
void descend_alpha(const uint8_t a[16], AlphaFit& best) {
    static constexpr int moves[6][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, 1}, {1, -1}};
    bool six = best.a0 <= best.a1;
    for (int step = 0; step < 16 && best.err > 0; ++step) {
        int lo = std::min(best.a0, best.a1), hi = std::max(best.a0, best.a1);
        uint32_t before = best.err;
        for (const auto& m : moves) {
            int l = lo + m[0], h = hi + m[1];
            if (l < 0 || h > 255 || l > h || (!six && l == h)) continue;
            try_alpha(a, l, h, six, best);
        }
        if (best.err >= before) return;
    }
}

template <Bc3Quality Q>
void encode_alpha(const Block& blk, uint8_t out[8]) {
    const int lo = blk.lo[3], hi = blk.hi[3];
    // 6-value mode can only pay where exact 0 or 255 meet other values.
    const bool extremes = lo == 0 || hi == 255;
    int lo6 = 0, hi6 = 0;
    if (extremes) {
        inner_alpha_range(blk.a, lo6, hi6);
        if (lo6 > hi6) lo6 = hi6 = 0;  // only 0 and 255: both are exact entries
    }
    if constexpr (Q == Bc3Quality::Fast) {
        // One fit, no error: the mode whose steps are finer, 6-value steps being range/5
        // of the inner texels against range/7 of all.
        Indices ix;
        if (extremes && 7 * (hi6 - lo6) < 5 * (hi - lo)) {
            fit_alpha<true, false>(blk.a, lo6, hi6, ix);
            write_alpha(out, lo6, hi6, pack3(ix));
        } else {
            project_alpha8(blk.a, lo, hi, ix);
            write_alpha(out, hi, lo, pack3(ix));
        }
        return;
    }
    AlphaFit best8, best6;
    try_alpha(blk.a, lo, hi, false, best8);
    if (extremes) try_alpha(blk.a, lo6, hi6, true, best6);
    // Least squares (and the descent) on the better mode only: the other rarely catches up
    // (descending both gained 0.06 dB on the MRI test volume for a quarter more time).
    AlphaFit& best = best6.err < best8.err ? best6 : best8;
    // Balanced stops here: a least-squares round gained 0.02 dB RGBA (0.7 dB alpha) on the
    // MRI brain for 30% of the balanced encode time.
    if constexpr (Q == Bc3Quality::Best) {
        refine_alpha(blk.a, best, 3);
        descend_alpha(blk.a, best);
    }
    write_alpha(out, best.a0, best.a1, pack3(best.ix));
}

// ---------------------------------------------------------------------------------------
// Colour encoding.

struct ColourFit {
    uint16_t c0 = 0, c1 = 0;
    uint32_t err = ~0u;
    Indices ix{};
};

inline void try_colour(const Block& blk, uint16_t c0, uint16_t c1, ColourFit& best) {
    Indices ix;
    uint32_t err = fit_colour(blk, c0, c1, ix);
    if (err < best.err) best.c0 = c0, best.c1 = c1, best.err = err, best.ix = ix;
}

constexpr int kShift565[3] = {11, 5, 0}, kMask565[3] = {31, 63, 31};
inline int code_of(uint16_t c, int ch) { return (c >> kShift565[ch]) & kMask565[ch]; }
inline uint16_t with_code(uint16_t c, int ch, int v) {
    return uint16_t((c & ~(kMask565[ch] << kShift565[ch])) | (v << kShift565[ch]));
}

// Do the codes of c0 and c1 differ by at most `d` in every channel?
inline bool near_codes(uint16_t c0, uint16_t c1, int d) {
    const int dr = (c0 >> 11) - (c1 >> 11), dg = ((c0 >> 5) & 63) - ((c1 >> 5) & 63);
    const int db = (c0 & 31) - (c1 & 31);
    const unsigned span = unsigned(2 * d);  // |x| <= d  <=>  x + d in [0, 2d], one compare
    return (unsigned(dr + d) <= span) & (unsigned(dg + d) <= span) & (unsigned(db + d) <= span);
}

// The single-colour endpoints of the mean colour.
inline void single_colour_endpoints(const ColourSums& m, uint16_t& c0, uint16_t& c1) {
    const Tables& t = kTables;
    int r = (m.s[0] + 8) >> 4, g = (m.s[1] + 8) >> 4, b = (m.s[2] + 8) >> 4;
    c0 = pack565(t.single5[r][0], t.single6[g][0], t.single5[b][0]);
    c1 = pack565(t.single5[r][1], t.single6[g][1], t.single5[b][1]);
}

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

inline int diagonal_flips(const Block& blk) {
    int signs;
#if VOLTEX_BC3_SSE2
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
    signs = _mm_movemask_ps(_mm_castsi128_ps(sums)) & 7;
#else
    int cr = (blk.lo[0] + blk.hi[0] + 1) >> 1, cg = (blk.lo[1] + blk.hi[1] + 1) >> 1;
    int cb = (blk.lo[2] + blk.hi[2] + 1) >> 1;
    int rg = 0, rb = 0, gb = 0;
    for (int i = 0; i < 16; ++i) {
        int r = blk.r[i] - cr, g = blk.g[i] - cg, b = blk.b[i] - cb;
        rg += r * g, rb += r * b, gb += g * b;
    }
    signs = (rg < 0 ? 1 : 0) | (rb < 0 ? 2 : 0) | (gb < 0 ? 4 : 0);
#endif
    int er = blk.hi[0] - blk.lo[0], eg = blk.hi[1] - blk.lo[1], eb = blk.hi[2] - blk.lo[2];
    int g_ref = (eg >= er) & (eg >= eb), r_ref = er >= eb;
    return kFlips[(g_ref ^ 1) * (2 - r_ref)][signs];
}

#if VOLTEX_BC3_SSE2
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
#endif

// The inset box with its diagonal: codes and their expansion.
// find_diagonal = false takes the main diagonal (min, min, min) - (max, max, max).
void box_endpoints(const Block& blk, uint16_t& c0, uint16_t& c1, Endpoints& ep, bool find_diagonal = true) {
    const int flips = find_diagonal ? diagonal_flips(blk) : 0;
#if VOLTEX_BC3_SSE2
    // Box, inset, diagonal, nearest codes and their expansion in one register:
    // q5 = (31x + 131) >> 8 and q6 = (63x + 129) >> 8 are the nearest codes after
    // expansion for every 8-bit x: the same as the tables the scalar version reads.
    const __m128i zero = _mm_setzero_si128();
    __m128i lh = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(blk.lo)), zero);
    __m128i L = _mm_unpacklo_epi64(lh, lh), H = _mm_unpackhi_epi64(lh, lh);
    __m128i I = _mm_srli_epi16(_mm_sub_epi16(H, L), 4);
    __m128i E = _mm_unpacklo_epi64(_mm_sub_epi16(H, I), _mm_add_epi16(L, I));
    __m128i m = load(kFlipMasks.m[flips]);
    E = _mm_or_si128(_mm_and_si128(m, _mm_shuffle_epi32(E, _MM_SHUFFLE(1, 0, 3, 2))),
                     _mm_andnot_si128(m, E));
    __m128i Q = _mm_srli_epi16(_mm_add_epi16(_mm_mullo_epi16(E, _mm_set_epi16(0, 31, 63, 31, 0, 31, 63, 31)),
                                             _mm_set_epi16(0, 131, 129, 131, 0, 131, 129, 131)), 8);
    __m128i X = _mm_or_si128(_mm_mullo_epi16(Q, _mm_set_epi16(0, 8, 4, 8, 0, 8, 4, 8)),
                             _mm_mulhi_epu16(Q, _mm_set_epi16(0, 16384, 4096, 16384, 0, 16384, 4096, 16384)));
    store(ep.x, X);
    __m128i codes = _mm_madd_epi16(Q, _mm_set_epi16(0, 1, 32, 2048, 0, 1, 32, 2048));
    codes = _mm_add_epi32(codes, _mm_srli_epi64(codes, 32));
    c0 = uint16_t(_mm_cvtsi128_si32(codes));
    c1 = uint16_t(_mm_cvtsi128_si32(_mm_srli_si128(codes, 8)));
#else
    int e0[3], e1[3];
    for (int k = 0; k < 3; ++k) {
        int inset = (blk.hi[k] - blk.lo[k]) >> 4;
        e0[k] = blk.hi[k] - inset, e1[k] = blk.lo[k] + inset;
    }
    for (int k = 0; k < 3; ++k)
        if (flips >> k & 1) std::swap(e0[k], e1[k]);
    const Tables& t = kTables;
    c0 = pack565(t.quant5[e0[0]], t.quant6[e0[1]], t.quant5[e0[2]]);
    c1 = pack565(t.quant5[e1[0]], t.quant6[e1[1]], t.quant5[e1[2]]);
    ep = endpoints_of(c0, c1);
#endif
}

// Fast: the bounding box inset by 1/16 of its extent on each side (the extremes are often
// outliers), its diagonal picked by the signs of the covariance (diagonal_flips),
// indices by projection. Boxes narrower than two 565 steps take the single-colour
// endpoints of their centre instead, with the 1/3 interpolant for every texel.
void encode_colour_fast(const Block& blk, uint8_t out[8]) {
    int extent = std::max({blk.hi[0] - blk.lo[0], blk.hi[1] - blk.lo[1], blk.hi[2] - blk.lo[2]});
    uint16_t c0, c1;
    if (extent <= 8) {
        const Tables& t = kTables;
        int r = (blk.lo[0] + blk.hi[0] + 1) >> 1, g = (blk.lo[1] + blk.hi[1] + 1) >> 1;
        int b = (blk.lo[2] + blk.hi[2] + 1) >> 1;
        c0 = pack565(t.single5[r][0], t.single6[g][0], t.single5[b][0]);
        c1 = pack565(t.single5[r][1], t.single6[g][1], t.single5[b][1]);
        write_colour(out, c0, c1, 0xAAAAAAAAu);
        return;
    }
    // Boxes up to 32 levels wide keep the main diagonal: premultiplied colours rise and fall
    // with alpha together, so a flip almost never pays there (no change in PSNR on the
    // classified MRI brain and CT engine; 10% of the fast time). A wrong diagonal in a box
    // that narrow costs about half its width plus the 565 rounding (21 levels at worst, in
    // tests/test_codec.cpp).
    Indices ix;
    Endpoints ep;
    box_endpoints(blk, c0, c1, ep, extent > 32);
    project_colour(blk, ep, ix);
    write_colour(out, c0, c1, pack2(ix));
}

// Endpoints at the extreme projections of the colours onto their principal axis, found
// by power iteration on the covariance.
void principal_endpoints(const Block& blk, const ColourSums& m, float e0[3], float e1[3]) {
    // 256 x the covariance, straight in floats: every term is an integer below 2^24.
    const float s0 = float(m.s[0]), s1 = float(m.s[1]), s2 = float(m.s[2]);
    const float c[6] = {16.0f * float(m.rr) - s0 * s0, 16.0f * float(m.gg) - s1 * s1,
                        16.0f * float(m.bb) - s2 * s2, 16.0f * float(m.rg) - s0 * s1,
                        16.0f * float(m.rb) - s0 * s2, 16.0f * float(m.gb) - s1 * s2};
    // Start from C (1,1,1): premultiplied colours grow together, so the principal axis is
    // rarely near-orthogonal to the grey axis; where it is, start from the row of the
    // largest variance instead. Two more steps (more changed nothing measurable on the
    // test volumes); no normalisation between them: entries are below 2^24, so three
    // products stay far inside the float range.
    float v[3] = {c[0] + c[3] + c[4], c[3] + c[1] + c[5], c[4] + c[5] + c[2]};
    if (std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]) < 0.25f * (c[0] + c[1] + c[2])) {
        if (c[0] >= c[1] && c[0] >= c[2]) v[0] = c[0], v[1] = c[3], v[2] = c[4];
        else if (c[1] >= c[2]) v[0] = c[3], v[1] = c[1], v[2] = c[5];
        else v[0] = c[4], v[1] = c[5], v[2] = c[2];
    }
    auto step = [&c](float (&w)[3]) {
        float x = w[0], y = w[1], z = w[2];
        w[0] = c[0] * x + c[3] * y + c[4] * z;
        w[1] = c[3] * x + c[1] * y + c[5] * z;
        w[2] = c[4] * x + c[5] * y + c[2] * z;
    };
    step(v);
    step(v);
    // Normalise (the largest component to 1), then project the colours: the extremes.
    float big = std::max(std::max(std::abs(v[0]), std::abs(v[1])), std::abs(v[2]));
    if (!(big > 1e-30f)) v[0] = v[1] = v[2] = big = 1.0f;  // no spread: any axis will do
    float inv = 1.0f / big;
    float u[3] = {v[0] * inv, v[1] * inv, v[2] * inv};
    float tmin, tmax;
    project_extremes(blk, u, tmin, tmax);
    float mean[3] = {float(m.s[0]) * (1.0f / 16), float(m.s[1]) * (1.0f / 16),
                     float(m.s[2]) * (1.0f / 16)};
    float tm = mean[0] * u[0] + mean[1] * u[1] + mean[2] * u[2];
    float n = 1.0f / (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    float l0 = (tmax - tm) * n, l1 = (tmin - tm) * n;
    for (int k = 0; k < 3; ++k) {
        e0[k] = mean[k] + l0 * u[k];
        e1[k] = mean[k] + l1 * u[k];
    }
}

// Least-squares endpoints for the indices of `fit`:
// minimises sum |x - (w*e0 + (1-w)*e1)|^2 with w = kColourWeight / 3.
bool colour_least_squares(const Block& blk, const ColourFit& fit, float e0[3], float e1[3]) {
    ColourMoments m = colour_moments(blk, fit.ix);
    // Normal equations with weights w and 3 - w, in thirds.
    int aa = m.ww, ab = 3 * m.w - m.ww, bb = 9 * 16 - 6 * m.w + m.ww;
    int det = aa * bb - ab * ab;
    if (det == 0) return false;
    float f = 3.0f / float(det);
    for (int c = 0; c < 3; ++c) {
        int xa = m.wx[c], xb = 3 * m.x[c] - m.wx[c];
        e0[c] = float(bb * xa - ab * xb) * f;
        e1[c] = float(aa * xb - ab * xa) * f;
    }
    return true;
}

// Least-squares rounds while they improve.
void refine_colour(const Block& blk, ColourFit& best, int rounds) {
    for (int r = 0; r < rounds && best.err > 0; ++r) {
        float e0[3], e1[3];
        if (!colour_least_squares(blk, best, e0, e1)) return;
        uint32_t before = best.err;
        try_colour(blk, quantise565(e0), quantise565(e1), best);
        if (best.err >= before) return;
    }
}

// For fixed indices the error of a channel depends on that channel's two codes alone:
// sum_k n_k p_k^2 - 2 p_k S_k (+ a constant), with n_k texels on entry k summing to S_k.
// So the best codes in a +-1 window around the current ones are found per channel from
// the index counts and sums; then the indices are re-fitted. Repeats while it improves.
void search_colour_window(const Block& blk, ColourFit& best, int rounds) {
    const int16_t* plane[3] = {blk.r, blk.g, blk.b};
    for (int round = 0; round < rounds && best.err > 0; ++round) {
        int n[4] = {0, 0, 0, 0}, s[3][4] = {};
        for (int i = 0; i < 16; ++i) {
            int k = best.ix.k[i];
            n[k] += 1;
            for (int c = 0; c < 3; ++c) s[c][k] += plane[c][i];
        }
        uint16_t c0 = best.c0, c1 = best.c1;
        for (int c = 0; c < 3; ++c) {
            int top = kMask565[c];
            int q0 = code_of(best.c0, c), q1 = code_of(best.c1, c);
            int best_e = 1 << 30, b0 = q0, b1 = q1;
            for (int x = std::max(0, q0 - 1); x <= std::min(top, q0 + 1); ++x) {
                int p0 = c == 1 ? expand6(x) : expand5(x);
                for (int y = std::max(0, q1 - 1); y <= std::min(top, q1 + 1); ++y) {
                    int p1 = c == 1 ? expand6(y) : expand5(y);
                    int p2 = third(p0, p1), p3 = third(p1, p0);
                    int e = p0 * (n[0] * p0 - 2 * s[c][0]) + p1 * (n[1] * p1 - 2 * s[c][1]) +
                            p2 * (n[2] * p2 - 2 * s[c][2]) + p3 * (n[3] * p3 - 2 * s[c][3]);
                    if (e < best_e) best_e = e, b0 = x, b1 = y;
                }
            }
            c0 = with_code(c0, c, b0), c1 = with_code(c1, c, b1);
        }
        if (c0 == best.c0 && c1 == best.c1) return;
        uint32_t before = best.err;
        try_colour(blk, c0, c1, best);
        if (best.err >= before) return;
    }
}

// +-1 descent on the six endpoint codes with exact re-fits.
void descend_colour(const Block& blk, ColourFit& best, int rounds) {
    for (int round = 0; round < rounds && best.err > 0; ++round) {
        uint32_t before = best.err;
        for (int e = 0; e < 2; ++e) {
            for (int c = 0; c < 3; ++c) {
                for (int d = -1; d <= 1; d += 2) {
                    uint16_t c0 = best.c0, c1 = best.c1;
                    uint16_t& ep = e ? c1 : c0;
                    int v = code_of(ep, c) + d;
                    if (v < 0 || v > kMask565[c]) continue;
                    ep = with_code(ep, c, v);
                    try_colour(blk, c0, c1, best);
                }
            }
        }
        if (best.err >= before) return;
    }
}

// Balanced: inset box (as fast) -> projected indices -> least-squares endpoints -> nearest
// codes -> projected indices. No error is needed on that path. Where the endpoints come
// within two codes per channel, the single-colour endpoints of the mean are the
// alternative, and exact fits decide.
// Measured on the MRI brain, CT engine and CT head (bench compress, 1 thread): starting
// from the box instead of the principal axis gained 0.01-0.13 dB and 17% time; a second
// least-squares round gained 0.04 dB on the brain for 20% more time, so there is one.
void encode_colour_balanced(const Block& blk, uint8_t out[8]) {
    uint16_t c0, c1;
    Endpoints ep;
    box_endpoints(blk, c0, c1, ep);
    if (!near_codes(c0, c1, 2)) {
        ColourFit axis;
        axis.c0 = c0, axis.c1 = c1;
        project_colour(blk, ep, axis.ix);
        float e0[3], e1[3];
        if (colour_least_squares(blk, axis, e0, e1)) c0 = quantise565(e0), c1 = quantise565(e1);
        if (!near_codes(c0, c1, 2)) {
            Indices ix;
            project_colour(blk, endpoints_of(c0, c1), ix);
            write_colour(out, c0, c1, pack2(ix));
            return;
        }
    }
    // Colours closer together than the 565 grid collapse onto one or two codes per
    // channel; the 1/3 interpolants of the single-colour tables reach between them.
    ColourFit best;
    try_colour(blk, c0, c1, best);
    single_colour_endpoints(colour_sums(blk), c0, c1);
    try_colour(blk, c0, c1, best);
    write_colour(out, best.c0, best.c1, pack2(best.ix));
}

// Best: the better of the principal-axis and inset-box endpoints, least squares while it
// improves (exact fits), the single-colour alternative for narrow blocks, then the
// per-channel window search and the descent.
void encode_colour_best(const Block& blk, uint8_t out[8]) {
    float e0[3], e1[3];
    ColourSums sums = colour_sums(blk);
    principal_endpoints(blk, sums, e0, e1);
    ColourFit best;
    try_colour(blk, quantise565(e0), quantise565(e1), best);
    uint16_t c0, c1;
    Endpoints box;
    box_endpoints(blk, c0, c1, box);  // the inset box starts better on a few blocks
    try_colour(blk, c0, c1, best);
    refine_colour(blk, best, 2);
    if (near_codes(best.c0, best.c1, 2)) {
        single_colour_endpoints(sums, c0, c1);
        try_colour(blk, c0, c1, best);
    }
    search_colour_window(blk, best, 4);
    descend_colour(blk, best, 2);  // more rounds: +0.003 dB
    write_colour(out, best.c0, best.c1, pack2(best.ix));
}

template <Bc3Quality Q>
void encode_colour(const Block& blk, uint8_t out[8]) {
    if constexpr (Q == Bc3Quality::Fast) encode_colour_fast(blk, out);
    else if constexpr (Q == Bc3Quality::Balanced) encode_colour_balanced(blk, out);
    else encode_colour_best(blk, out);
}

// A block of one colour: the single-colour tables, index 2 everywhere.
void encode_colour_single(int r, int g, int b, uint8_t out[8]) {
    const Tables& t = kTables;
    uint16_t c0 = pack565(t.single5[r][0], t.single6[g][0], t.single5[b][0]);
    uint16_t c1 = pack565(t.single5[r][1], t.single6[g][1], t.single5[b][1]);
    write_colour(out, c0, c1, 0xAAAAAAAAu);
}

// ---------------------------------------------------------------------------------------
// Whole blocks.

// All 64 bytes zero: eight 64-bit words OR-ed together.
inline bool all_zero(const uint8_t* p) {
    uint64_t w[8];
    std::memcpy(w, p, 64);
    return ((w[0] | w[1]) | (w[2] | w[3]) | ((w[4] | w[5]) | (w[6] | w[7]))) == 0;
}

// CheckZero = false where the caller has already found the block not all zero.
// A block that is not all zero; a half is constant where its minima equal its maxima.
template <Bc3Quality Q>
Bc3BlockKind encode_loaded_block(const Block& blk, uint8_t out[16]) {
    const bool flat_colour = blk.lo[0] == blk.hi[0] && blk.lo[1] == blk.hi[1] && blk.lo[2] == blk.hi[2];
    const bool flat_alpha = blk.lo[3] == blk.hi[3];
    if (flat_alpha) write_alpha(out, blk.lo[3], blk.lo[3], 0);  // a0 = a1: 6-value mode, entry 0 exact
    else encode_alpha<Q>(blk, out);
    if (flat_colour) encode_colour_single(blk.lo[0], blk.lo[1], blk.lo[2], out + 8);
    else encode_colour<Q>(blk, out + 8);
    return flat_colour && flat_alpha ? Bc3BlockKind::Constant : Bc3BlockKind::General;
}

template <Bc3Quality Q>
Bc3BlockKind encode_block(const uint8_t rgba[64], uint8_t out[16]) {
    if (all_zero(rgba)) {
        std::memset(out, 0, 16);  // a0 = a1 = 0 and c0 = c1 = 0: every texel decodes to 0
        return Bc3BlockKind::Transparent;
    }
    Block blk;
    load_block(rgba, blk);
    return encode_loaded_block<Q>(blk, out);
}

// Block rows [begin, end) of the volume (row r = block row r % bh of slice r / bh).
// Transparent blocks, most of a classified volume, are recognised in the rows themselves:
// four 16-byte loads OR-ed together, and sixteen zero bytes out.
template <Bc3Quality Q>
void encode_rows(const RgbaVolume& src, std::size_t begin, std::size_t end, uint8_t* out,
                 uint64_t& transparent_out, uint64_t& constant_out) {
    // Counters in registers: through the references, every uint8_t store to `out` (which
    // may alias them) would put a load and a store of each counter in every iteration.
    uint64_t transparent = 0, constant = 0;
    const uint32_t w = src.dims[0], h = src.dims[1];
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4, full = w / 4;
    alignas(16) uint8_t texels[64];
    for (std::size_t r = begin; r < end; ++r) {
        uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
        const uint8_t* rows[4];
        for (uint32_t y = 0; y < 4; ++y) rows[y] = src.texel(0, std::min(4 * by + y, h - 1), z);
        uint32_t bx = 0;
#if VOLTEX_BC3_SSE2
        // Full blocks four at a time: a zero test for each, and groups of four transparent
        // blocks (the common case) out in one go.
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
                    ++transparent;
                    continue;
                }
                Block blk;
                load_block(v[b][0], v[b][1], v[b][2], v[b][3], blk);
                constant += encode_loaded_block<Q>(blk, out + 16 * b) == Bc3BlockKind::Constant;
            }
        }
#endif
        // The rest of the row, and the partial block at its end (edge replication).
        for (; bx < bw; ++bx, out += 16) {
            if (bx < full) {
                for (int y = 0; y < 4; ++y) std::memcpy(texels + 16 * y, rows[y] + 16 * bx, 16);
            } else {
                gather_bc3_block(src, bx, by, z, texels);
            }
            Bc3BlockKind kind = encode_block<Q>(texels, out);
            transparent += kind == Bc3BlockKind::Transparent;
            constant += kind == Bc3BlockKind::Constant;
        }
    }
    transparent_out += transparent, constant_out += constant;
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
    // Chunks of about 4096 blocks, each writing its own rows of `out`. Measured on the MRI
    // brain, 2 threads against 1: fast scaled 1.80-1.87x with 1024-block chunks and
    // 1.92-1.95x with 4096 (16384 gained nothing more). A chunk still takes only a few
    // milliseconds at best quality, so cancellation and progress stay prompt.
    std::size_t chunk = std::max<std::size_t>(1, 4096 / std::max<uint32_t>(1, bw));
    bool ok = pool.parallel_for(
        std::size_t(bh) * src.dims[2], chunk,
        [&](std::size_t begin, std::size_t end) {
            uint64_t nt = 0, nc = 0;
            uint8_t* dst = out + begin * bw * 16;
            switch (q) {
            case Bc3Quality::Fast: encode_rows<Bc3Quality::Fast>(src, begin, end, dst, nt, nc); break;
            case Bc3Quality::Balanced:
                encode_rows<Bc3Quality::Balanced>(src, begin, end, dst, nt, nc);
                break;
            case Bc3Quality::Best: encode_rows<Bc3Quality::Best>(src, begin, end, dst, nt, nc); break;
            }
            transparent += nt;
            constant += nc;
        },
        cancel, progress);
    if (stats) {
        stats->blocks = uint64_t(bw) * bh * src.dims[2];
        stats->transparent_blocks = transparent.load();
        stats->constant_blocks = constant.load();
    }
    return ok;
}

void decode_bc3_block(const uint8_t in[16], uint8_t rgba[64]) {
    uint8_t ap[8];
    alpha_palette(in[0], in[1], ap);
    uint64_t aidx = 0;
    for (int i = 0; i < 6; ++i) aidx |= uint64_t(in[2 + i]) << (8 * i);
    ColourPalette cp = colour_palette(uint16_t(in[8] | in[9] << 8), uint16_t(in[10] | in[11] << 8));
    uint32_t cidx = uint32_t(in[12]) | uint32_t(in[13]) << 8 | uint32_t(in[14]) << 16 |
                    uint32_t(in[15]) << 24;
    for (int i = 0; i < 16; ++i) {
        int k = int(cidx >> (2 * i)) & 3;
        rgba[4 * i + 0] = uint8_t(cp.r[k]);
        rgba[4 * i + 1] = uint8_t(cp.g[k]);
        rgba[4 * i + 2] = uint8_t(cp.b[k]);
        rgba[4 * i + 3] = ap[(aidx >> (3 * i)) & 7];
    }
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

uint32_t block_squared_error(const uint8_t a[64], const uint8_t b[64]) {
    uint32_t e = 0;
    for (int i = 0; i < 64; ++i) {
        int d = a[i] - b[i];
        e += uint32_t(d * d);
    }
    return e;
}

}  // namespace voltex

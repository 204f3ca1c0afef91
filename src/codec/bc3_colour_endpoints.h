// Colour endpoints of a BC3 block: the search for c0, c1 and the indices at each quality
// level, against plain squared error.
//   fast      bounding box inset by 1/16, diagonal from the signs of the channel
//             covariances (boxes over 32 levels wide), nearest 565 codes, indices by
//             projection; boxes narrower than two 565 steps take the single-colour
//             endpoints of their centre.
//   balanced  the inset box of fast -> projected indices -> least-squares endpoints ->
//             nearest codes -> projected indices; where they end up within two codes per
//             channel, exact fits decide between them and the single-colour endpoints of
//             the mean.
//   best      the better of principal-axis (power iteration on the covariance) and
//             inset-box endpoints, least squares with exact fits while it improves, the
//             single-colour alternative, then for fixed indices the optimal codes in a
//             +-1 window per channel (the error is separable then) with re-fits, then a
//             +-1 descent on the six codes with exact re-fits.
// The round counts were measured on classified MRI brain and CT engine volumes: more power
// iterations, least-squares or descent rounds each changed PSNR by less than 0.05 dB.
#pragma once
#include <algorithm>
#include <cmath>

#include "codec/bc_colour_kernels.h"
#include "codec/texture_encoding.h"

namespace voltex::bc {

struct ColourFit {
    uint16_t c0 = 0, c1 = 0;
    uint32_t err = ~0u;
    Indices ix{};
};

inline void try_colour(const Block& blk, uint16_t c0, uint16_t c1, ColourFit& best) {
    Indices ix;
    uint32_t err = simd::fit_colour(blk, c0, c1, ix);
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

// Fast: the bounding box inset by 1/16 of its extent on each side (the extremes are often
// outliers), its diagonal picked by the signs of the covariance (diagonal_flips),
// indices by projection. Boxes narrower than two 565 steps take the single-colour
// endpoints of their centre instead, with the 1/3 interpolant for every texel.
inline void encode_colour_fast(const Block& blk, uint8_t out[8]) {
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
    // Boxes up to 32 levels wide keep the main diagonal: a block's colours mostly rise and
    // fall together (premultiplied ones with alpha, straight ones along the TF's colour map),
    // so a flip almost never pays there (no change in PSNR on the classified MRI brain and CT
    // engine, premultiplied and straight; 10% of the fast time). A wrong diagonal in a box
    // that narrow costs about half its width plus the 565 rounding (21 levels at worst, in
    // tests/test_codec.cpp).
    Indices ix;
    Endpoints ep;
    box_endpoints(blk, c0, c1, ep, extent > 32);
    simd::project_colour(blk, ep, ix);
    write_colour(out, c0, c1, simd::pack2(ix));
}

// Endpoints at the extreme projections of the colours onto their principal axis, found
// by power iteration on the covariance.
inline void principal_endpoints(const Block& blk, const ColourSums& m, float e0[3], float e1[3]) {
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
    simd::project_extremes(blk, u, tmin, tmax);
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
inline bool colour_least_squares(const Block& blk, const ColourFit& fit, float e0[3], float e1[3]) {
    ColourMoments m = simd::colour_moments(blk, fit.ix);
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
inline void refine_colour(const Block& blk, ColourFit& best, int rounds) {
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
inline void search_colour_window(const Block& blk, ColourFit& best, int rounds) {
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
inline void descend_colour(const Block& blk, ColourFit& best, int rounds) {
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
inline void encode_colour_balanced(const Block& blk, uint8_t out[8]) {
    uint16_t c0, c1;
    Endpoints ep;
    box_endpoints(blk, c0, c1, ep);
    if (!near_codes(c0, c1, 2)) {
        ColourFit axis;
        axis.c0 = c0, axis.c1 = c1;
        simd::project_colour(blk, ep, axis.ix);
        float e0[3], e1[3];
        if (colour_least_squares(blk, axis, e0, e1)) c0 = quantise565(e0), c1 = quantise565(e1);
        if (!near_codes(c0, c1, 2)) {
            Indices ix;
            simd::project_colour(blk, simd::endpoints_of(c0, c1), ix);
            write_colour(out, c0, c1, simd::pack2(ix));
            return;
        }
    }
    // Colours closer together than the 565 grid collapse onto one or two codes per
    // channel; the 1/3 interpolants of the single-colour tables reach between them.
    ColourFit best;
    try_colour(blk, c0, c1, best);
    single_colour_endpoints(simd::colour_sums(blk), c0, c1);
    try_colour(blk, c0, c1, best);
    write_colour(out, best.c0, best.c1, simd::pack2(best.ix));
}

// Best: the better of the principal-axis and inset-box endpoints, least squares while it
// improves (exact fits), the single-colour alternative for narrow blocks, then the
// per-channel window search and the descent.
inline void encode_colour_best(const Block& blk, uint8_t out[8]) {
    float e0[3], e1[3];
    ColourSums sums = simd::colour_sums(blk);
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
    write_colour(out, best.c0, best.c1, simd::pack2(best.ix));
}

template <Bc3Quality Q>
inline void encode_colour(const Block& blk, uint8_t out[8]) {
    if constexpr (Q == Bc3Quality::Fast) encode_colour_fast(blk, out);
    else if constexpr (Q == Bc3Quality::Balanced) encode_colour_balanced(blk, out);
    else encode_colour_best(blk, out);
}

// A block of one colour: the single-colour tables, index 2 everywhere.
inline void encode_colour_single(int r, int g, int b, uint8_t out[8]) {
    const Tables& t = kTables;
    uint16_t c0 = pack565(t.single5[r][0], t.single6[g][0], t.single5[b][0]);
    uint16_t c1 = pack565(t.single5[r][1], t.single6[g][1], t.single5[b][1]);
    write_colour(out, c0, c1, 0xAAAAAAAAu);
}
}  // namespace voltex::bc

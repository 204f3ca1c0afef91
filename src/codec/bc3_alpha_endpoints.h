// Alpha endpoints of a BC3 block, which are also the whole of a BC4 block: the search for
// a0, a1 and the indices at each quality level, against plain squared error.
//   fast      min/max in the mode with the finer steps; 8-value indices by projection,
//             6-value ones by exact fit.
//   balanced  min/max in both modes (exact fits), the better one; indices balanced so the
//             block's mean error is near zero between decoders (balance_alpha).
//   best      balanced's fits, then least squares while it improves and a +-1 descent on
//             the endpoints, then balanced too.
// The round counts were measured on classified MRI brain and CT engine volumes: more
// least-squares or descent rounds changed PSNR by less than 0.05 dB.
#pragma once
#include <algorithm>

#include "codec/bc_alpha_kernels.h"
#include "codec/texture_encoding.h"

namespace voltex::bc {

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
    uint32_t err = six ? simd::fit_alpha<true>(a, lo, hi, ix) : simd::fit_alpha<false>(a, lo, hi, ix);
    if (err < best.err) best.a0 = a0, best.a1 = a1, best.err = err, best.ix = ix;
}


// Least-squares endpoints of the mode of `fit` for its indices: minimises
// sum (x - (w*a0 + (1-w)*a1))^2 over the texels on endpoint or interpolated entries.
inline bool alpha_least_squares(const uint8_t a[16], const AlphaFit& fit, int& lo, int& hi) {
    bool six = fit.a0 <= fit.a1;
    int s = six ? 5 : 7;
    AlphaMoments m = simd::alpha_moments(a, fit.ix, six);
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
inline void refine_alpha(const uint8_t a[16], AlphaFit& best, int rounds) {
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
inline void descend_alpha(const uint8_t a[16], AlphaFit& best) {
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

// The palettes of an endpoint pair under both roundings of the interpolants (bc_format.h),
// computed again only when the pair changes: the steps after the fit below read them up to
// nine times a block (2.4% of balanced's instructions on the MRI brain, callgrind).
struct AlphaPalettes {
    int a0 = -1, a1 = -1;
    uint8_t pn[8], pt[8];
    const AlphaPalettes& of(int x0, int x1) {
        if (x0 != a0 || x1 != a1) {
            a0 = x0, a1 = x1;
            alpha_palette(x0, x1, pn, Rounding::Nearest);
            alpha_palette(x0, x1, pt, Rounding::Truncate);
        }
        return *this;
    }
};

// Squared error of the indices `ix` for endpoints a0, a1 under both roundings of the
// interpolants: the error a block has on the decoders users have.
inline uint32_t alpha_error_both_roundings(const uint8_t a[16], int a0, int a1, const Indices& ix,
                                           AlphaPalettes& pal) {
    const uint8_t *pn = pal.of(a0, a1).pn, *pt = pal.pt;
    uint32_t e = 0;
    for (int i = 0; i < 16; ++i) {
        const int dn = pn[ix.k[i]] - a[i], dt = pt[ix.k[i]] - a[i];
        e += uint32_t(dn * dn + dt * dt);
    }
    return e;
}

// Signed error sum of `fit` (a decoder rounding to nearest).
inline int alpha_error_sum(const uint8_t a[16], const AlphaFit& fit, AlphaPalettes& pal) {
    const uint8_t* p = pal.of(fit.a0, fit.a1).pn;
    int sum = 0;
    for (int i = 0; i < 16; ++i) sum += p[fit.ix.k[i]] - a[i];
    return sum;
}

// The block's mean opacity is what the rays crossing it sum. A nearest-entry fit of min/max
// endpoints is biased where the values are skewed inside the palette's gaps: a classified
// volume has many more faint texels than dense ones, most of a gap's texels sit near its
// lower entry and round down, and the picture comes out dark. Shifting both endpoints by the
// mean error (a least-squares intercept) removes that at no cost in squared error when it
// fits; it is kept where the squared error under both roundings does not grow.
inline void centre_alpha(const uint8_t a[16], AlphaFit& best, AlphaPalettes& pal) {
    const int sum = alpha_error_sum(a, best, pal);
    if (sum > -8 && sum < 8) return;  // mean within half a level
    const int shift = -(sum >= 0 ? (sum + 8) / 16 : -((-sum + 8) / 16));
    const bool six = best.a0 <= best.a1;
    const int lo = std::min(best.a0, best.a1) + shift, hi = std::max(best.a0, best.a1) + shift;
    if (lo < 0 || hi > 255 || (!six && lo == hi)) return;
    AlphaFit moved;
    try_alpha(a, lo, hi, six, moved);
    const uint32_t before = alpha_error_both_roundings(a, best.a0, best.a1, best.ix, pal);
    if (alpha_error_both_roundings(a, moved.a0, moved.a1, moved.ix, pal) <= before) best = moved;
}

// An 8-value range that is a multiple of 7 has whole-number interpolants, which every decoder
// decodes alike. The fit above is against a decoder that rounds to nearest; one that truncates
// (lavapipe) takes a level off the interpolants whose fraction is a half or more, and opacity
// a third of a level low on average is a darker picture. So the nearest ranges of whole steps
// (7k and 7k + 7 for a range of 7k + r, centred on the fit) compete with the fit, all scored
// under both roundings together. Only ranges under 36 are tried: above, a level is a small
// part of a step, and the search cost balanced 17% of its time on the MRI brain.
inline void prefer_whole_steps(const uint8_t a[16], AlphaFit& best, AlphaPalettes& pal) {
    if (best.a0 <= best.a1) return;  // 6-value mode: its 0 and 255 are exact already
    const int lo = best.a1, d = best.a0 - best.a1;
    if (d % 7 == 0 || d >= 36) return;
    uint32_t err = alpha_error_both_roundings(a, best.a0, best.a1, best.ix, pal);
    for (int k = std::max(d / 7, 1); k <= d / 7 + 1 && 7 * k <= 255; ++k) {
        const int w = 7 * k;
        const int l = std::clamp(lo + (d - w) / 2, 0, 255 - w);
        Indices ix;
        const uint32_t e = 2 * simd::fit_alpha<false>(a, l, l + w, ix);
        if (e < err) err = e, best.a0 = l + w, best.a1 = l, best.ix = ix;
    }
}

// A range of at most 7 fits an 8-value palette of whole steps, base..base+7: every texel
// exact, and exact in every decoder, since the interpolants are integers that neither
// rounding moves. Where opacity is a few levels (skin at 1-3/255 in a CT), a decoder that
// truncates (lavapipe does) would otherwise lose a level on the interpolated texels, a
// third of skin's opacity.
inline bool encode_alpha_small_range(const uint8_t a[16], int lo, int hi, uint8_t out[8]) {
    if (hi - lo > 7) return false;
    const int base = std::min(lo, 248);
    Indices ix;
    simd::fit_alpha<false, false>(a, base, base + 7, ix);
    write_alpha(out, base + 7, base, simd::pack3(ix));
    return true;
}

// The block's opacity sum is what rays crossing it add up, on every decoder: with the
// endpoints fixed, indices are moved to the neighbouring entry (by value) where that brings
// the block's mean error, taken halfway between a rounding and a truncating decoder, closest
// to zero for the least added squared error, until the mean is within 1/8 of a level. A
// nearest-entry fit leaves most of a gap's faint texels rounding down (classified volumes hold
// far more faint texels than dense ones), a small negative bias per block that hundreds of
// samples a ray turn into a darker picture (VolPack MRI head, balanced: picture 52.6 -> 53.6 dB
// on a rounding decoder, 51.2 -> 52.2 on a truncating one; texel PSNR unchanged).
inline void balance_alpha(const uint8_t a[16], AlphaFit& best, AlphaPalettes& pal) {
    // Only blocks whose palette steps are at most 8 levels (faint and soft tissue, where the
    // bias adds up over hundreds of samples): in wider ones a moved texel costs a wide step.
    const int span = std::abs(best.a0 - best.a1);
    if (span > (best.a0 > best.a1 ? 56 : 40)) return;
    const uint8_t *pn = pal.of(best.a0, best.a1).pn, *pt = pal.pt;
    int mid[8];  // twice the decoders' mean value of each entry
    for (int k = 0; k < 8; ++k) mid[k] = pn[k] + pt[k];
    // Entries in order of value, and each entry's place in that order: fixed by the mode,
    // as the interpolants run from a0 to a1 (8 values: a1, the interpolants from a1's side,
    // a0; 6 values: 0, a0, the interpolants, a1, 255). Sorting the values instead was 6% of
    // balanced's instructions on the MRI brain (callgrind), for the same bytes.
    static constexpr int kOrder[2][8] = {{1, 7, 6, 5, 4, 3, 2, 0}, {6, 0, 2, 3, 4, 5, 1, 7}};
    static constexpr int kPlace[2][8] = {{7, 0, 6, 5, 4, 3, 2, 1}, {1, 6, 2, 3, 4, 5, 0, 7}};
    const int* order = kOrder[best.a0 <= best.a1];
    const int* place = kPlace[best.a0 <= best.a1];
    int sum = 0;  // in half levels
    for (int i = 0; i < 16; ++i) sum += mid[best.ix.k[i]] - 2 * a[i];
    for (int round = 0; round < 16 && (sum > 4 || sum < -4); ++round) {
        const int dir = sum > 0 ? -1 : 1;
        int pick = -1, pick_entry = 0, pick_cost = 0;
        for (int i = 0; i < 16; ++i) {
            const int r = place[best.ix.k[i]] + dir;
            if (r < 0 || r > 7) continue;
            const int k = order[r], delta = mid[k] - mid[best.ix.k[i]];
            if (std::abs(sum + delta) >= std::abs(sum)) continue;
            const int now = 2 * a[i] - mid[best.ix.k[i]], then = 2 * a[i] - mid[k];
            const int cost = then * then - now * now;
            if (pick < 0 || cost < pick_cost) pick = i, pick_entry = k, pick_cost = cost;
        }
        if (pick < 0) break;
        sum += mid[pick_entry] - mid[best.ix.k[pick]];
        best.ix.k[pick] = uint8_t(pick_entry);
    }
}

template <Bc3Quality Q>
inline void encode_alpha(const uint8_t a[16], int lo, int hi, uint8_t out[8]) {
    if (encode_alpha_small_range(a, lo, hi, out)) return;
    // 6-value mode can only pay where exact 0 or 255 meet other values.
    const bool extremes = lo == 0 || hi == 255;
    int lo6 = 0, hi6 = 0;
    if (extremes) {
        simd::inner_alpha_range(a, lo6, hi6);
        if (lo6 > hi6) lo6 = hi6 = 0;  // only 0 and 255: both are exact entries
    }
    if constexpr (Q == Bc3Quality::Fast) {
        // One fit, no error: the mode whose steps are finer, 6-value steps being range/5
        // of the inner texels against range/7 of all.
        // (No balance_alpha here: it cost fast 2.4x its time on the MRI brain.)
        Indices ix;
        if (extremes && 7 * (hi6 - lo6) < 5 * (hi - lo)) {
            simd::fit_alpha<true, false>(a, lo6, hi6, ix);
            write_alpha(out, lo6, hi6, simd::pack3(ix));
        } else {
            simd::project_alpha8(a, lo, hi, ix);
            write_alpha(out, hi, lo, simd::pack3(ix));
        }
        return;
    }
    AlphaFit best8, best6;
    try_alpha(a, lo, hi, false, best8);
    if (extremes) try_alpha(a, lo6, hi6, true, best6);
    // Least squares (and the descent) on the better mode only: the other rarely catches up
    // (descending both gained 0.06 dB on the MRI test volume for a quarter more time).
    AlphaFit& best = best6.err < best8.err ? best6 : best8;
    // Balanced stops here: a least-squares round gained 0.02 dB RGBA (0.7 dB alpha) on the
    // MRI brain for 30% of the balanced encode time.
    if constexpr (Q == Bc3Quality::Best) {
        refine_alpha(a, best, 3);
        descend_alpha(a, best);
    }
    AlphaPalettes pal;
    centre_alpha(a, best, pal);
    prefer_whole_steps(a, best, pal);
    balance_alpha(a, best, pal);
    write_alpha(out, best.a0, best.a1, simd::pack3(best.ix));
}

}  // namespace voltex::bc

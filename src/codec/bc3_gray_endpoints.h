// Colour endpoints of gray blocks, whose texels all have r = g = b: a grayscale TF makes
// every block it shows one. Gray in must come out gray, and the fit is one-dimensional.
//
// Red and blue share their 5-bit codes. Green takes, for each endpoint, the 6-bit code whose
// expansion is nearest the red one's (gray_green); the final green pair is then picked near
// those so that the block's mean green matches its mean red (gray_green_codes). For a texel
// of value v, palette entry k costs 2(v - R_k)^2 + (v - G_k)^2 = 3v^2 - 2v S_k + Q_k, with
// S_k = 2R_k + G_k and Q_k = 2R_k^2 + G_k^2: a line in v. With c0 >= c1 in every channel
// the entries in increasing S are 1, 3, 2, 0, and each takes the values between its line's
// crossings with its neighbours. So three thresholds give every index, and the error of an
// endpoint pair follows from the counts and sums of the values above each threshold: cheap
// enough to search a window of red code pairs exactly.
//   fast      the inset box of the values (as bc3_colour_endpoints.h), nearest codes;
//             boxes narrower than two 5-bit steps take the single-colour endpoints of
//             their centre; the greens by the linear rule (gray_green_codes_fast).
//   balanced  fast's pair and the single-colour pair of the mean, then the +-1 window of
//             red code pairs around the better one.
//   best      balanced's two, five pairs whose interpolated entries fall on the block's
//             extremes, then +-1 windows while they improve (four at most).
// Measured on the CT head and the InVesalius cranium with a grayscale TF (bench compress):
// against the general fit followed by keep_gray, which this replaces for non-constant gray
// blocks, balanced +0.5 dB RGB; in best, a +-2 window added 0.02 dB for 60% more time and
// least-squares rounds nothing; in balanced, best's five pairs added 0.04 dB for 90% more.
#pragma once
#include <algorithm>

#include "codec/bc3_colour_endpoints.h"
#include "codec/bc_gray_kernels.h"

namespace voltex::bc {

// Is every texel gray (r = g = b)?
inline bool is_gray(const Block& blk) {
    int diff = 0;
    for (int i = 0; i < 16; ++i) diff |= (blk.r[i] ^ blk.g[i]) | (blk.r[i] ^ blk.b[i]);
    return diff == 0;
}

// The green code nearest a red code's expansion: round(expand5(r) * 63 / 255).
constexpr int gray_green(int r5) { return (expand5(r5) * 63 + 127) / 255; }

// Green codes for red codes r0, r1 given how many texels take each palette entry: among the
// three codes nearest each red endpoint's expansion, the pair whose decoded green sums over
// the block closest to the decoded red, then the closest texel by texel (the first such pair
// with d0, then d1, from -1 to 1). The block's mean green then equals its mean red to within
// about a level (the 6-bit grid does not hold every 5-bit value), and over many blocks the
// differences cancel. Returns |sum of G - R| over the block.
inline int gray_green_codes(int r0, int r1, const int count[4], int& g0, int& g1) {
    const int er0 = expand5(r0), er1 = expand5(r1);
    const int red[4] = {er0, er1, third(er0, er1), third(er1, er0)};
    const int c0 = gray_green(r0), c1 = gray_green(r1);
    int best_sum = -1, best_abs = 0;
    g0 = c0, g1 = c1;
    for (int d0 = -1; d0 <= 1; ++d0)
        for (int d1 = -1; d1 <= 1; ++d1) {
            const int x = c0 + d0, y = c1 + d1;
            if (x < 0 || x > 63 || y < 0 || y > 63) continue;
            const int ex = expand6(x), ey = expand6(y);
            const int green[4] = {ex, ey, third(ex, ey), third(ey, ex)};
            int sum = 0, abs_sum = 0;
            for (int k = 0; k < 4; ++k) {
                const int d = green[k] - red[k];
                sum += count[k] * d;
                abs_sum += count[k] * (d < 0 ? -d : d);
            }
            sum = sum < 0 ? -sum : sum;
            if (best_sum < 0 || sum < best_sum || (sum == best_sum && abs_sum < best_abs))
                best_sum = sum, best_abs = abs_sum, g0 = x, g1 = y;
        }
    return best_sum;
}

// Fast's green codes: gray_green_codes with the interpolants' rounding left out, so that the
// block's green minus red sum is linear in the two endpoints' offsets: 3 x the sum is
// A dx + B dy, A = 3 n0 + 2 n2 + n3 and B = 3 n1 + n2 + 2 n3 texel thirds on each endpoint,
// dx and dy the endpoints' decoded green minus red. The same nine candidates, in the same
// order.
struct GrayGreenOffsets {
    int8_t d[32][3];  // expand6(code) - expand5(r) for code gray_green(r) - 1 .. + 1, clamped
};

constexpr GrayGreenOffsets make_gray_green_offsets() {
    GrayGreenOffsets t{};
    for (int r = 0; r < 32; ++r)
        for (int k = 0; k < 3; ++k)
            t.d[r][k] = int8_t(expand6(std::clamp(gray_green(r) + k - 1, 0, 63)) - expand5(r));
    return t;
}

inline constexpr GrayGreenOffsets kGrayGreenOffsets = make_gray_green_offsets();

inline void gray_green_codes_fast(int r0, int r1, const int count[4], int& g0, int& g1) {
    const int a = 3 * count[0] + 2 * count[2] + count[3], b = 3 * count[1] + count[2] + 2 * count[3];
    const int8_t* dx = kGrayGreenOffsets.d[r0];
    const int8_t* dy = kGrayGreenOffsets.d[r1];
    int best = -1, best_key = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const int sum = a * dx[i] + b * dy[j], abs_sum = a * std::abs(dx[i]) + b * std::abs(dy[j]);
            const int key = std::abs(sum) * 1024 + abs_sum;  // abs_sum < 48 * 7 < 1024
            if (best < 0 || key < best_key) best = 3 * i + j, best_key = key;
        }
    g0 = std::clamp(gray_green(r0) + best / 3 - 1, 0, 63), g1 = std::clamp(gray_green(r1) + best % 3 - 1, 0, 63);
}

// Gray in, gray out, for a colour half already encoded (the constant blocks' single-colour
// endpoints): blue takes red's codes, green the codes gray_green_codes picks for the
// indices as they are. BC3 decodes four colours whatever the endpoint order, so changing
// one channel's codes changes nothing else.
inline void keep_gray(uint8_t colour[8]) {
    const uint64_t half = get64(colour);
    const uint16_t c0 = uint16_t(half), c1 = uint16_t(half >> 16);
    const uint32_t idx = uint32_t(half >> 32);
    int count[4] = {0, 0, 0, 0};
    for (int i = 0; i < 16; ++i) ++count[(idx >> (2 * i)) & 3];
    const int r0 = code_of(c0, 0), r1 = code_of(c1, 0);
    int g0, g1;
    gray_green_codes(r0, r1, count, g0, g1);
    write_colour(colour, pack565(r0, g0, r0), pack565(r1, g1, r1), idx);
}

// The palette of red codes r0 >= r1 with their gray greens, as lines in v.
struct GrayLines {
    int S[4], Q[4];
};

constexpr GrayLines gray_lines(int r0, int r1) {
    const int R0 = expand5(r0), R1 = expand5(r1);
    const int G0 = expand6(gray_green(r0)), G1 = expand6(gray_green(r1));
    const int R[4] = {R0, R1, third(R0, R1), third(R1, R0)}, G[4] = {G0, G1, third(G0, G1), third(G1, G0)};
    GrayLines l{};
    for (int k = 0; k < 4; ++k) l.S[k] = 2 * R[k] + G[k], l.Q[k] = 2 * R[k] * R[k] + G[k] * G[k];
    return l;
}

// Thresholds t0 < t1 < t2 between the lines in increasing S: v > t_j prefers the next
// entry (ties to the lower one). False where an entry is never the nearest (equal lines,
// or crossings out of order); then the exact per-texel fit decides.
constexpr bool gray_thresholds(const GrayLines& l, int t[3]) {
    for (int j = 0; j < 3; ++j) {
        const int a = kGrayOrder[j], b = kGrayOrder[j + 1];
        const int ds = l.S[b] - l.S[a], dq = l.Q[b] - l.Q[a];
        if (ds <= 0 || dq < 0) return false;
        t[j] = dq / (2 * ds);  // v > dq / 2ds exactly when v > floor(dq / 2ds), for integer v
    }
    return t[0] < t[1] && t[1] < t[2];
}

// The thresholds of every red code pair r0 >= r1, built at compile time, so that an
// evaluation does no division. t[3] = 1 where they are valid.
struct GrayThresholdTable {
    int16_t t[32][32][4];
};

constexpr GrayThresholdTable make_gray_thresholds() {
    GrayThresholdTable tab{};
    for (int r0 = 0; r0 < 32; ++r0)
        for (int r1 = 0; r1 <= r0; ++r1) {
            int t[3] = {0, 0, 0};
            const bool ok = gray_thresholds(gray_lines(r0, r1), t);
            for (int j = 0; j < 3; ++j) tab.t[r0][r1][j] = int16_t(t[j]);
            tab.t[r0][r1][3] = ok;
        }
    return tab;
}

inline constexpr GrayThresholdTable kGrayThresholds = make_gray_thresholds();

// The exact nearest entry of each texel where the thresholds are not valid: narrow pairs
// whose rounded entries coincide, r0 = r1 above all. Ties go to the interpolated entries
// first (2, 3, then 0, 1): with equal red codes every entry decodes the same red, and only
// the interpolated ones let two green codes reach between the 6-bit grid's values, which
// the block's mean green needs where red's expansion falls between them (a red of 156
// has greens 154 and 158 on either side; their third, 155 or 157, is a level away).
inline int gray_fit_exact(const Block& blk, const GrayLines& l, GrayIndices* out) {
    constexpr int kOrder[4] = {2, 3, 0, 1};
    int e = 0;
    if (out) out->count[0] = out->count[1] = out->count[2] = out->count[3] = 0;
    for (int i = 0; i < 16; ++i) {
        const int v = blk.r[i];
        int best = l.Q[2] - 2 * v * l.S[2], bk = 2;
        for (int j = 1; j < 4; ++j) {
            const int k = kOrder[j];
            const int c = l.Q[k] - 2 * v * l.S[k];
            if (c < best) best = c, bk = k;
        }
        e += best;
        if (out) out->ix.k[i] = uint8_t(bk), ++out->count[bk];
    }
    return e;
}

// Error of red codes r0 >= r1 (and their gray greens) less the constant 3 sum v^2, with
// each texel on its nearest entry.
inline int gray_error(const Block& blk, int r0, int r1) {
    const GrayLines l = gray_lines(r0, r1);
    const int16_t* tt = kGrayThresholds.t[r0][r1];
    if (tt[3]) {
        const int t[3] = {tt[0], tt[1], tt[2]};
        const GrayAbove a = simd::gray_above(blk.r, t);
        const int cnt[4] = {16 - a.n[0], a.n[0] - a.n[1], a.n[1] - a.n[2], a.n[2]};
        const int sum[4] = {a.sum - a.s[0], a.s[0] - a.s[1], a.s[1] - a.s[2], a.s[2]};
        int e = 0;
        for (int j = 0; j < 4; ++j) {
            const int k = kGrayOrder[j];
            e += cnt[j] * l.Q[k] - 2 * l.S[k] * sum[j];
        }
        return e;
    }
    return gray_fit_exact(blk, l, nullptr);
}

// The indices of red codes r0 >= r1, each texel on its nearest entry.
inline void gray_fit(const Block& blk, int r0, int r1, GrayIndices& out) {
    const int16_t* tt = kGrayThresholds.t[r0][r1];
    if (tt[3]) {
        const int t[3] = {tt[0], tt[1], tt[2]};
        simd::gray_indices(blk.r, t, out);
    } else {
        gray_fit_exact(blk, gray_lines(r0, r1), &out);
    }
}

struct GrayFit {
    int r0 = 0, r1 = 0, err = 0;
};

// Not inlined: a dozen inlined copies made the gray fit four times the size of the rest of
// the encoder and balanced 28% slower (a gray block loop, 227 against 290 ns a block).
[[gnu::noinline]] inline void try_gray(const Block& blk, int r0, int r1, GrayFit& best) {
    if (r0 < r1) std::swap(r0, r1);
    if (r1 < 0 || r0 > 31) return;
    const int e = gray_error(blk, r0, r1);
    if (e < best.err) best = {r0, r1, e};
}

// Every pair within `radius` codes of the best one's; true if one was better.
inline bool search_gray_window(const Block& blk, GrayFit& best, int radius) {
    const GrayFit start = best;
    for (int a = start.r0 - radius; a <= start.r0 + radius; ++a)
        for (int b = start.r1 - radius; b <= start.r1 + radius; ++b)
            if ((a != start.r0 || b != start.r1) && b <= a) try_gray(blk, a, b, best);
    return best.err < start.err;
}

// The search scores pairs with the gray greens of their red codes, not with the greens the
// block's mean then gets. Where no green pair brings the mean within a level (a red that
// falls between two greens, with most texels on it: 140 has 138 and 142), this takes the
// pair of least error in the +-2 window around the best whose greens do, if one does.
// Measured on the gray zoo of tests/test_bc3_fidelity.cpp: it runs on 8 of its 2,304 blocks,
// and the worst block's mean G - R went from 1.94 to 1.44 levels (balanced and best).
inline bool keep_gray_mean(const Block& blk, GrayFit& best, GrayIndices& gi, int& g0, int& g1) {
    GrayFit c[25];
    int n = 0;
    for (int a = best.r0 - 2; a <= best.r0 + 2; ++a)
        for (int b = best.r1 - 2; b <= best.r1 + 2; ++b)
            if (b <= a && b >= 0 && a <= 31 && (a != best.r0 || b != best.r1)) c[n++] = {a, b, gray_error(blk, a, b)};
    std::sort(c, c + n, [](const GrayFit& x, const GrayFit& y) {
        return x.err != y.err ? x.err < y.err : (x.r0 != y.r0 ? x.r0 < y.r0 : x.r1 < y.r1);
    });
    for (int i = 0; i < n; ++i) {
        GrayIndices cgi;
        gray_fit(blk, c[i].r0, c[i].r1, cgi);
        int x, y;
        if (gray_green_codes(c[i].r0, c[i].r1, cgi.count, x, y) <= 16) {
            best = c[i], gi = cgi, g0 = x, g1 = y;
            return true;
        }
    }
    return false;
}

template <Bc3Quality Q>
inline void encode_colour_gray(const Block& blk, uint8_t out[8]) {
    const Tables& t = kTables;
    const int lo = blk.lo[0], hi = blk.hi[0], inset = (hi - lo) >> 4;
    GrayFit best;
    if (Q == Bc3Quality::Fast && hi - lo <= 8) {
        const int c = (lo + hi + 1) >> 1;
        best.r0 = std::max(t.single5[c][0], t.single5[c][1]), best.r1 = std::min(t.single5[c][0], t.single5[c][1]);
    } else {
        best.r0 = t.quant5[hi - inset], best.r1 = t.quant5_up[lo + inset];
    }
    if constexpr (Q != Bc3Quality::Fast) {
        best.err = gray_error(blk, best.r0, best.r1);
        int total = 0;
        for (int i = 0; i < 16; ++i) total += blk.r[i];
        const int m = (total + 8) >> 4;
        try_gray(blk, t.single5[m][0], t.single5[m][1], best);
        if constexpr (Q == Bc3Quality::Balanced) {
            search_gray_window(blk, best, 1);
        } else {
            // Pairs whose interpolated entries fall on the extremes instead of their
            // endpoints: blocks of two clusters (an edge) or clamped at 0 or 255 are often
            // fitted best by a wider pair whose thirds hit the clusters.
            const int e_hi = expand5(t.quant5[hi]), e_lo = expand5(t.quant5_up[lo]);
            try_gray(blk, t.quant5[hi], nearest_code<5>(float(3 * lo - 2 * e_hi)), best);
            try_gray(blk, nearest_code<5>(float(3 * hi - 2 * e_lo)), t.quant5_up[lo], best);
            try_gray(blk, nearest_code<5>(float(2 * hi - lo)), nearest_code<5>(float(2 * lo - hi)), best);
            try_gray(blk, t.quant5[hi], nearest_code<5>(0.5f * float(3 * lo - e_hi)), best);
            try_gray(blk, nearest_code<5>(0.5f * float(3 * hi - e_lo)), t.quant5_up[lo], best);
            for (int round = 0; round < 4 && search_gray_window(blk, best, 1); ++round) {
            }
        }
    }
    GrayIndices gi;
    gray_fit(blk, best.r0, best.r1, gi);
    int g0, g1;
    if constexpr (Q == Bc3Quality::Fast) {
        gray_green_codes_fast(best.r0, best.r1, gi.count, g0, g1);
    } else {
        if (gray_green_codes(best.r0, best.r1, gi.count, g0, g1) > 16) keep_gray_mean(blk, best, gi, g0, g1);
    }
    write_colour(out, pack565(best.r0, g0, best.r0), pack565(best.r1, g1, best.r1), simd::pack2(gi.ix));
}

}  // namespace voltex::bc

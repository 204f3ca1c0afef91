// Tables the BC3 encoder reads, built at compile time from the decoder's arithmetic
// (bc_format.h): the nearest 565 code of every 8-bit value, and the "optimal single colour"
// endpoint pairs.
#pragma once
#include <algorithm>
#include <cstdint>

#include "codec/bc_format.h"

namespace voltex::bc {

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


}  // namespace voltex::bc

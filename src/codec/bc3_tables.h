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
    // Nearest 5- / 6-bit code of each 8-bit value, measured after expansion. A value midway
    // between two codes (one in 16 for 5 bits, one in 4 for 6) takes the lower code in
    // `quant` and the higher in `quant_up`: the upper endpoint of a box rounds its ties down
    // and the lower one up, so that neither drags the block's mean (ties all going down
    // darkened fast's blocks by 0.3 levels). The SSE2 box_codes formulas compute the same.
    uint8_t quant5[256], quant6[256], quant5_up[256], quant6_up[256];
    // "Optimal single colour": for each 8-bit value, the codes (e0, e1) whose interpolant
    // (2*e0 + e1)/3 decodes closest to it under both roundings of the interpolant (see
    // fill_channel_tables). A constant block uses index 2 for every texel, so the three
    // channels share one index.
    uint8_t single5[256][2], single6[256][2];
};

template <int Bits>
constexpr void fill_channel_tables(uint8_t quant[256], uint8_t quant_up[256], uint8_t single[256][2]) {
    constexpr int n = 1 << Bits, none = 1 << 30;
    for (int v = 0; v < 256; ++v) {
        int low = 0, high = 0;
        for (int q = 1; q < n; ++q) {
            const int d = expand_bits<Bits>(q) - v, dl = expand_bits<Bits>(low) - v, dh = expand_bits<Bits>(high) - v;
            if (d * d < dl * dl) low = q;
            if (d * d <= dh * dh) high = q;
        }
        quant[v] = uint8_t(low), quant_up[v] = uint8_t(high);
    }
    // Every code pair once, scored for the values near what it decodes to: the squared
    // error under a decoder that rounds the interpolant to nearest plus that under one that
    // truncates (bc_format.h), then the narrowest pair. Scoring one decoder alone picks pairs
    // whose interpolant sits on a third that the other rounds a level down: lavapipe
    // truncates, and a gray ramp of constant blocks then came out 1/3 level dark on average,
    // more in green, whose sixth bit the tables reach more values with.
    int score[256] = {};
    for (int v = 0; v < 256; ++v) score[v] = none;
    for (int e0 = 0; e0 < n; ++e0) {
        for (int e1 = 0; e1 < n; ++e1) {
            const int x0 = expand_bits<Bits>(e0), x1 = expand_bits<Bits>(e1);
            const int vn = third(x0, x1, Rounding::Nearest), vt = third(x0, x1, Rounding::Truncate);
            const int s = x0 > x1 ? x0 - x1 : x1 - x0;
            for (int v = std::max(vt - 4, 0); v <= std::min(vn + 4, 255); ++v) {
                const int c = 1024 * ((vn - v) * (vn - v) + (vt - v) * (vt - v)) + s;
                if (c < score[v]) score[v] = c, single[v][0] = uint8_t(e0), single[v][1] = uint8_t(e1);
            }
        }
    }
}

constexpr Tables make_tables() {
    Tables t{};
    fill_channel_tables<5>(t.quant5, t.quant5_up, t.single5);
    fill_channel_tables<6>(t.quant6, t.quant6_up, t.single6);
    return t;
}

constexpr Tables kTables = make_tables();

// Nearest code of a real channel value (clamped to [0, 255]), measured after expansion. The
// comparison is with the real value: a table of half steps sent the values within a quarter
// of a midpoint, one in 16 of them, to the lower code, which darkened every least-squares
// endpoint by 0.24 levels on average and the blocks with it.
template <int Bits>
inline int nearest_code(float x) {
    constexpr int top = (1 << Bits) - 1;
    x = std::clamp(x, 0.0f, 255.0f);
    const int q = std::min(int(x * float(top) / 255.0f), top - 1);  // expand(q) <= x + 1 < expand(q + 2)
    const float below = x - float(expand_bits<Bits>(q)), above = float(expand_bits<Bits>(q + 1)) - x;
    return above < below ? q + 1 : q;
}

// Nearest 565 codes of a real colour.
inline uint16_t quantise565(const float e[3]) {
    return pack565(nearest_code<5>(e[0]), nearest_code<6>(e[1]), nearest_code<5>(e[2]));
}

}  // namespace voltex::bc

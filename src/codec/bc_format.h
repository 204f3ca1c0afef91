// What a BC3 / BC4 block decodes to: the decoder's arithmetic, shared by the decoders and by
// every error estimate of the encoders, and the packing of a block's two 8-byte halves.
//
// Layout (Khronos Data Format Specification, "S3TC compressed texture image formats" and
// "RGTC"): a BC3 block is an alpha half (bytes 0-7) and a colour half (bytes 8-15); a BC4
// block is one alpha-style half holding the red channel.
//   alpha half   bytes 0-1 endpoints a0, a1; bytes 2-7 16 x 3-bit indices, texel 0 lowest
//                a0 >  a1: 8 values a0, a1, (6a0+a1)/7, ..., (a0+6a1)/7
//                a0 <= a1: 6 values a0, a1, (4a0+a1)/5, ..., (a0+4a1)/5, then 0 and 255
//   colour half  bytes 0-3 endpoints c0, c1 as little-endian RGB565 (red in the top bits);
//                bytes 4-7 16 x 2-bit indices: c0, c1, (2c0+c1)/3, (c0+2c1)/3 (BC3 always
//                uses the 4-colour interpretation, whatever the order of c0 and c1)
//
// The specification defines the interpolants as exact rationals. Decoders round them
// differently: this decoder by default to the nearest integer; libsquish, some GPUs and
// lavapipe (Mesa 22.3: of the CT head's BC3 texels, 99.9% of colour and 99.8% of alpha values
// match truncation, 86-90% rounding to nearest) truncate. Rounding::Nearest and
// Rounding::Truncate model the two; the encoder scores its final choices under both.
#pragma once
#include <cstdint>
#include <cstring>

namespace voltex::bc {

enum class Rounding : uint8_t { Nearest, Truncate };

constexpr int expand5(int v) { return (v << 3) | (v >> 2); }  // 5 -> 8 bits by replication
constexpr int expand6(int v) { return (v << 2) | (v >> 4); }  // 6 -> 8 bits

// The interpolants, rounded to nearest (the default) or truncated.
constexpr int third(int a, int b, Rounding r = Rounding::Nearest) {  // (2a + b) / 3
    return (2 * a + b + (r == Rounding::Nearest ? 1 : 0)) / 3;
}
constexpr int seventh(int a, int b, int i, Rounding r = Rounding::Nearest) {
    return ((7 - i) * a + i * b + (r == Rounding::Nearest ? 3 : 0)) / 7;
}
constexpr int fifth(int a, int b, int i, Rounding r = Rounding::Nearest) {
    return ((5 - i) * a + i * b + (r == Rounding::Nearest ? 2 : 0)) / 5;
}

// The 8 alpha values of endpoints a0, a1; their order selects the mode.
inline void alpha_palette(int a0, int a1, uint8_t p[8], Rounding r = Rounding::Nearest) {
    p[0] = uint8_t(a0);
    p[1] = uint8_t(a1);
    if (a0 > a1) {
        for (int i = 1; i <= 6; ++i) p[i + 1] = uint8_t(seventh(a0, a1, i, r));
    } else {
        for (int i = 1; i <= 4; ++i) p[i + 1] = uint8_t(fifth(a0, a1, i, r));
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

inline ColourPalette colour_palette(uint16_t c0, uint16_t c1, Rounding rd = Rounding::Nearest) {
    Rgb x = unpack565(c0), y = unpack565(c1);
    return {{int16_t(x.r), int16_t(y.r), int16_t(third(x.r, y.r, rd)), int16_t(third(y.r, x.r, rd))},
            {int16_t(x.g), int16_t(y.g), int16_t(third(x.g, y.g, rd)), int16_t(third(y.g, x.g, rd))},
            {int16_t(x.b), int16_t(y.b), int16_t(third(x.b, y.b, rd)), int16_t(third(y.b, x.b, rd))}};
}

// One little-endian 64-bit store per half.
inline void put64(uint8_t* p, uint64_t v) {
    uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));  // a single store once optimised
    std::memcpy(p, b, 8);
}

inline uint64_t get64(const uint8_t* p) {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(p[i]) << (8 * i);
    return v;
}

inline void write_alpha(uint8_t* out, int a0, int a1, uint64_t idx) {
    put64(out, uint64_t(a0) | uint64_t(a1) << 8 | idx << 16);
}

inline void write_colour(uint8_t* out, uint16_t c0, uint16_t c1, uint32_t idx) {
    put64(out, uint64_t(c0) | uint64_t(c1) << 16 | uint64_t(idx) << 32);
}

// The 16 values of an alpha half (also a whole BC4 block).
inline void decode_alpha_half(const uint8_t in[8], uint8_t out[16], Rounding r = Rounding::Nearest) {
    uint8_t p[8];
    alpha_palette(in[0], in[1], p, r);
    const uint64_t idx = get64(in) >> 16;
    for (int i = 0; i < 16; ++i) out[i] = p[(idx >> (3 * i)) & 7];
}

}  // namespace voltex::bc

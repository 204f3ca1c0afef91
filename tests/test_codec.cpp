// BC3 codec, texture encoding, KTX2 files, peers and the codec benchmark.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "codec/bc3_block.h"
#include "codec/codec_benchmark.h"
#include "codec/ktx2.h"
#include "codec/peer_encoders.h"
#include "codec/texture_encoding.h"
#include "util/error.h"
#include "test_support.h"

namespace voltex {
namespace {

using test::output_dir;

using Block = std::array<uint8_t, 64>;
constexpr Bc3Quality kQualities[] = {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best};

Block round_trip(const Block& in, Bc3Quality q, uint8_t* code = nullptr) {
    uint8_t c[16];
    encode_bc3_block(in.data(), c, q);
    if (code) std::memcpy(code, c, 16);
    Block out;
    decode_bc3_block(c, out.data());
    return out;
}

int max_abs_error(const Block& a, const Block& b) {
    int m = 0;
    for (int i = 0; i < 64; ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}

double psnr(double squared_error, double samples) {
    return squared_error == 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 * samples / squared_error);
}

// Rounded exact interpolant: the reference for the decoder.
int lerp(int a, int b, int num, int den) { return int(std::lround((num * a + (den - num) * b) / double(den))); }

Block premultiplied_random(std::mt19937& rng) {
    Block b;
    for (int i = 0; i < 16; ++i) {
        int a = int(rng() % 256);
        b[4 * i + 3] = uint8_t(a);
        for (int c = 0; c < 3; ++c) b[4 * i + c] = uint8_t(a ? rng() % (a + 1) : 0);
    }
    return b;
}

// A smooth block: a colour ramp along a random direction with a little noise, premultiplied.
Block smooth_random(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double base = u(rng) * 0.6, slope = u(rng) * 0.4, angle = u(rng) * 6.283;
    double tint[3] = {0.5 + 0.5 * u(rng), 0.2 + 0.8 * u(rng), 0.1 + 0.9 * u(rng)};
    Block b;
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) {
            double t = base + slope * (std::cos(angle) * x + std::sin(angle) * y) / 4.0 +
                       0.02 * (u(rng) - 0.5);
            t = std::clamp(t, 0.0, 1.0);
            uint8_t* p = &b[4 * (4 * y + x)];
            p[3] = uint8_t(std::lround(255 * t));
            for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::lround(255 * t * tint[c] * t));
        }
    }
    return b;
}

std::string temp_path(const std::string& name) { return output_dir() + "/" + name; }

// A classified-looking volume: smooth blobs, transparent below a threshold, premultiplied.
RgbaVolume phantom(uint32_t w, uint32_t h, uint32_t d, uint32_t seed = 1) {
    RgbaVolume v;
    v.dims = {w, h, d};
    v.rgba.resize(4 * v.voxel_count());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    struct Blob { double x, y, z, r; };
    std::vector<Blob> blobs;
    for (int i = 0; i < 6; ++i) blobs.push_back({u(rng) * w, u(rng) * h, u(rng) * d, 3 + u(rng) * w / 3});
    for (uint32_t z = 0; z < d; ++z)
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                double s = 0;
                for (const Blob& b : blobs) {
                    double dx = x - b.x, dy = y - b.y, dz = z - b.z;
                    s += std::exp(-(dx * dx + dy * dy + dz * dz) / (b.r * b.r));
                }
                double t = std::clamp((s - 0.3) / 0.9, 0.0, 1.0);
                uint8_t* p = &v.rgba[4 * ((std::size_t(z) * h + y) * w + x)];
                p[3] = uint8_t(std::lround(255 * t));
                p[0] = uint8_t(std::lround(255 * t * (0.55 + 0.45 * t)));
                p[1] = uint8_t(std::lround(255 * t * (0.15 + 0.8 * t * t)));
                p[2] = uint8_t(std::lround(255 * t * (0.35 * (1 - t) + 0.6 * t * t * t)));
            }
    return v;
}

// ------------------------------------------------------------------------------------------
// Decoder against blocks built by hand from the specification's formulas.

TEST(Bc3Decode, EightValueAlphaAndFourColours) {
    uint8_t c[16] = {};
    c[0] = 200, c[1] = 100;  // a0 > a1: eight values
    uint64_t aidx = 0;
    for (int i = 0; i < 16; ++i) aidx |= uint64_t(i % 8) << (3 * i);
    for (int i = 0; i < 6; ++i) c[2 + i] = uint8_t(aidx >> (8 * i));
    c[8] = 0x00, c[9] = 0xF8;   // c0 = 0xF800: red 31 -> 255
    c[10] = 0xE0, c[11] = 0x07; // c1 = 0x07E0: green 63 -> 255
    uint32_t cidx = 0;
    for (int i = 0; i < 16; ++i) cidx |= uint32_t(i % 4) << (2 * i);
    std::memcpy(c + 12, &cidx, 4);  // little-endian host assumed by the test only
    Block out;
    decode_bc3_block(c, out.data());
    const int alpha[8] = {200, 100, lerp(200, 100, 6, 7), lerp(200, 100, 5, 7), lerp(200, 100, 4, 7),
                          lerp(200, 100, 3, 7), lerp(200, 100, 2, 7), lerp(200, 100, 1, 7)};
    const int red[4] = {255, 0, lerp(255, 0, 2, 3), lerp(255, 0, 1, 3)};
    for (int i = 0; i < 16; ++i) {
        EXPECT_EQ(out[4 * i + 3], alpha[i % 8]) << "texel " << i;
        EXPECT_EQ(out[4 * i + 0], red[i % 4]) << "texel " << i;
        EXPECT_EQ(out[4 * i + 1], 255 - red[i % 4]) << "texel " << i;
        EXPECT_EQ(out[4 * i + 2], 0);
    }
    EXPECT_EQ(alpha[2], 186);  // (6*200 + 100) / 7 = 185.71
    EXPECT_EQ(red[2], 170);
}

TEST(Bc3Decode, SixValueAlphaAndColourOrderIgnored) {
    uint8_t c[16] = {};
    c[0] = 50, c[1] = 150;  // a0 <= a1: six values, then 0 and 255
    uint64_t aidx = 0;
    for (int i = 0; i < 16; ++i) aidx |= uint64_t(7 - i % 8) << (3 * i);
    for (int i = 0; i < 6; ++i) c[2 + i] = uint8_t(aidx >> (8 * i));
    // c0 = pure blue (0x001F) < c1 = pure red (0xF800): BC1 would switch to 3 colours and
    // black; BC3 must still interpolate four colours.
    c[8] = 0x1F, c[9] = 0x00, c[10] = 0x00, c[11] = 0xF8;
    c[12] = c[13] = c[14] = c[15] = 0xFF;  // every texel index 3 = (c0 + 2c1) / 3
    Block out;
    decode_bc3_block(c, out.data());
    const int alpha[8] = {50, 150, 70, 90, 110, 130, 0, 255};
    for (int i = 0; i < 16; ++i) {
        EXPECT_EQ(out[4 * i + 3], alpha[7 - i % 8]) << "texel " << i;
        EXPECT_EQ(out[4 * i + 0], 170);  // red: (0 + 2*255) / 3
        EXPECT_EQ(out[4 * i + 1], 0);
        EXPECT_EQ(out[4 * i + 2], 85);   // blue: (255 + 0) / 3
    }
}

TEST(Bc3Decode, Rgb565ExpandsByBitReplication) {
    for (int v = 0; v < 32; ++v) {
        uint8_t c[16] = {};
        uint16_t c0 = uint16_t(v << 11 | (2 * v) << 5 | v);
        c[8] = uint8_t(c0), c[9] = uint8_t(c0 >> 8);
        Block out;
        decode_bc3_block(c, out.data());
        EXPECT_EQ(out[0], (v << 3) | (v >> 2));
        EXPECT_EQ(out[1], ((2 * v) << 2) | ((2 * v) >> 4));
        EXPECT_EQ(out[2], (v << 3) | (v >> 2));
    }
}

// ------------------------------------------------------------------------------------------
// Fast paths.

TEST(Bc3Encode, TransparentBlockIsAllZero) {
    Block zero{};
    for (Bc3Quality q : kQualities) {
        uint8_t c[16];
        std::memset(c, 0xCD, 16);
        EXPECT_EQ(encode_bc3_block_kind(zero.data(), c, q), Bc3BlockKind::Transparent);
        for (uint8_t b : c) EXPECT_EQ(b, 0);
        EXPECT_EQ(round_trip(zero, q), zero);
    }
}

// The single-colour tables reach the nearest value any endpoint pair can give with one index
// shared by the texels: at most 1 away for every 8-bit value (5- and 6-bit channels alike).
// A constant block's colour is the 1/3 interpolant of a pair of codes, which decoders round
// to nearest or truncate: the pair must be the best for both together (least summed squared
// error of the two decodes, by brute force over all pairs), and within 1 of the value under
// either decoder.
TEST(Bc3Encode, ConstantBlocksUseOptimalSingleColourEndpoints) {
    auto expand5 = [](int v) { return (v << 3) | (v >> 2); };
    auto expand6 = [](int v) { return (v << 2) | (v >> 4); };
    auto best_score = [](int v, int bits, auto expand) {
        int best = 1 << 30;
        for (int a = 0; a < (1 << bits); ++a)
            for (int b = 0; b < (1 << bits); ++b) {
                const int n = (2 * expand(a) + expand(b) + 1) / 3 - v, t = (2 * expand(a) + expand(b)) / 3 - v;
                best = std::min(best, n * n + t * t);
            }
        return best;
    };
    int worst = 0;
    for (int v = 0; v < 256; ++v) {
        Block b;
        for (int i = 0; i < 16; ++i) {
            b[4 * i] = uint8_t(v), b[4 * i + 1] = uint8_t(255 - v), b[4 * i + 2] = uint8_t(v / 2);
            b[4 * i + 3] = uint8_t(255 - v / 3);
        }
        const int want[3] = {v, 255 - v, v / 2};
        const int best[3] = {best_score(v, 5, expand5), best_score(255 - v, 6, expand6), best_score(v / 2, 5, expand5)};
        for (Bc3Quality q : kQualities) {
            uint8_t c[16];
            EXPECT_EQ(encode_bc3_block_kind(b.data(), c, q), Bc3BlockKind::Constant);
            Block nearest, truncated;
            decode_bc3_block(c, nearest.data(), bc::Rounding::Nearest);
            decode_bc3_block(c, truncated.data(), bc::Rounding::Truncate);
            for (int ch = 0; ch < 3; ++ch) {
                const int n = nearest[ch] - want[ch], t = truncated[ch] - want[ch];
                EXPECT_EQ(n * n + t * t, best[ch]) << "value " << want[ch] << ", channel " << ch;
            }
            for (int i = 0; i < 16; ++i) EXPECT_EQ(nearest[4 * i + 3], b[3]) << "alpha must be exact";
            worst = std::max({worst, max_abs_error(b, nearest), max_abs_error(b, truncated)});
        }
    }
    EXPECT_LE(worst, 1);
}

TEST(Bc3Encode, ConstantHalvesAreExactOrOptimal) {
    std::mt19937 rng(7);
    for (Bc3Quality q : kQualities) {
        // Constant alpha with varying colour: alpha exact.
        Block b = premultiplied_random(rng);
        for (int i = 0; i < 16; ++i) b[4 * i + 3] = 255;
        Block out = round_trip(b, q);
        for (int i = 0; i < 16; ++i) EXPECT_EQ(out[4 * i + 3], 255);
        // Constant colour with varying alpha: colour within the single-colour bound.
        for (int i = 0; i < 16; ++i) b[4 * i] = 90, b[4 * i + 1] = 33, b[4 * i + 2] = 7, b[4 * i + 3] = uint8_t(90 + 10 * i);
        out = round_trip(b, q);
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) EXPECT_LE(std::abs(out[4 * i + c] - b[4 * i + c]), 1);
    }
}

// ------------------------------------------------------------------------------------------
// Alpha modes.

TEST(Bc3Encode, SixValueModeKeepsExactZeroAndOpaque) {
    // Transparent and opaque texels next to intermediate ones: only the 6-value mode can hold
    // 0, 255 and a fine ramp at once.
    Block b{};
    const int alphas[16] = {0, 0, 255, 255, 100, 110, 120, 130, 140, 150, 0, 255, 105, 125, 145, 0};
    for (int i = 0; i < 16; ++i) {
        b[4 * i + 3] = uint8_t(alphas[i]);
        b[4 * i] = uint8_t(alphas[i] / 2), b[4 * i + 1] = uint8_t(alphas[i] / 3);
    }
    for (Bc3Quality q : kQualities) {
        uint8_t code[16];
        Block out = round_trip(b, q, code);
        EXPECT_LE(code[0], code[1]) << quality_name(q) << ": expected 6-value mode";
        for (int i = 0; i < 16; ++i) {
            if (alphas[i] == 0 || alphas[i] == 255) EXPECT_EQ(out[4 * i + 3], alphas[i]) << i;
            else EXPECT_LE(std::abs(out[4 * i + 3] - alphas[i]), 5) << quality_name(q) << " texel " << i;
        }
    }
}

TEST(Bc3Encode, EightValueModeForRampsWithoutExtremes) {
    Block b{};
    for (int i = 0; i < 16; ++i) b[4 * i + 3] = uint8_t(60 + 9 * i), b[4 * i] = uint8_t(30 + 4 * i);
    for (Bc3Quality q : kQualities) {
        uint8_t code[16];
        Block out = round_trip(b, q, code);
        EXPECT_GT(code[0], code[1]) << quality_name(q) << ": expected 8-value mode";
        // 16 values over a range of 135 on 8 levels: half a step is 9.6.
        for (int i = 0; i < 16; ++i) EXPECT_LE(std::abs(out[4 * i + 3] - b[4 * i + 3]), 10);
    }
}

// ------------------------------------------------------------------------------------------
// Error bounds on synthetic blocks. Bounds were measured and carry a margin; they guard
// against regressions, not against the last tenth of a dB.

TEST(Bc3Encode, GradientBlock) {
    Block b;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            uint8_t* p = &b[4 * (4 * y + x)];
            p[0] = uint8_t(40 + 16 * x), p[1] = uint8_t(40 + 16 * x + 8 * y), p[2] = uint8_t(20 + 4 * x);
            p[3] = uint8_t(120 + 16 * x);
        }
    const int bound[3] = {24, 16, 16};  // measured 20, 13, 13
    for (int qi = 0; qi < 3; ++qi) {
        Block out = round_trip(b, kQualities[qi]);
        EXPECT_LE(max_abs_error(b, out), bound[qi]) << quality_name(kQualities[qi]);
    }
}

TEST(Bc3Encode, TwoColourBlockWithRepresentableColoursIsExact) {
    // Two 565-exact colours with exact alphas: balanced and best find them exactly.
    Block b;
    for (int i = 0; i < 16; ++i) {
        bool first = (i * 7) % 3 == 0;
        uint8_t* p = &b[4 * i];
        p[0] = first ? 255 : 0, p[1] = first ? 0 : 130, p[2] = first ? 66 : 255;  // 130 = expand6(32)
        p[3] = first ? 255 : 40;
    }
    EXPECT_EQ(max_abs_error(b, round_trip(b, Bc3Quality::Balanced)), 0);
    EXPECT_EQ(max_abs_error(b, round_trip(b, Bc3Quality::Best)), 0);
    EXPECT_LE(max_abs_error(b, round_trip(b, Bc3Quality::Fast)), 24);
}

TEST(Bc3Encode, AntiCorrelatedChannelsFindTheirDiagonal) {
    // Red rises while blue falls: the box diagonal from (min, min, min) to (max, max, max)
    // would miss every texel; the covariance signs flip it.
    Block b;
    for (int i = 0; i < 16; ++i) {
        uint8_t* p = &b[4 * i];
        p[0] = uint8_t(20 + 14 * i), p[1] = 100, p[2] = uint8_t(230 - 14 * i), p[3] = 255;
    }
    // 16 ramp values on 4 levels 70 apart: up to about 35 off.
    for (Bc3Quality q : kQualities) EXPECT_LE(max_abs_error(b, round_trip(b, q)), 40) << quality_name(q);
    // The same with green rising too (red is then the reference for blue).
    for (int i = 0; i < 16; ++i) b[4 * i + 1] = uint8_t(10 + 5 * i);
    for (Bc3Quality q : kQualities) EXPECT_LE(max_abs_error(b, round_trip(b, q)), 40) << quality_name(q);
}

// Fast keeps the main diagonal for boxes up to 32 levels wide. The worst case for that, red
// and blue crossing over the full 32 levels, is off by half the width plus the 565 rounding
// (bound 22, measured 21); the other levels still find the diagonal (bound 7: one level more
// than the squared-error fit alone since the codes also serve truncating decoders).
TEST(Bc3Encode, NarrowAntiCorrelatedBoxesStayWithinTwoThirdsOfTheirWidth) {
    Block b;
    for (int i = 0; i < 16; ++i) {
        uint8_t* p = &b[4 * i];
        p[0] = uint8_t(100 + 2 * i), p[1] = 80, p[2] = uint8_t(132 - 2 * i), p[3] = 200;
    }
    EXPECT_LE(max_abs_error(b, round_trip(b, Bc3Quality::Fast)), 22);
    EXPECT_LE(max_abs_error(b, round_trip(b, Bc3Quality::Balanced)), 7);
    EXPECT_LE(max_abs_error(b, round_trip(b, Bc3Quality::Best)), 7);
}

struct SetError {
    double psnr;
    int max_error;
};

template <typename Make>
SetError set_error(Bc3Quality q, Make make, int n = 400) {
    std::mt19937 rng(12345);
    double sq = 0;
    int mx = 0;
    for (int i = 0; i < n; ++i) {
        Block b = make(rng);
        Block out = round_trip(b, q);
        sq += block_squared_error(b.data(), out.data());
        mx = std::max(mx, max_abs_error(b, out));
    }
    return {psnr(sq, 64.0 * n), mx};
}

TEST(Bc3Encode, RandomPremultipliedBlocksQualityOrder) {
    SetError f = set_error(Bc3Quality::Fast, premultiplied_random);
    SetError m = set_error(Bc3Quality::Balanced, premultiplied_random);
    SetError b = set_error(Bc3Quality::Best, premultiplied_random);
    EXPECT_GE(m.psnr, f.psnr);
    EXPECT_GE(b.psnr, m.psnr);
    // Noise has no structure to find: about 18-19 dB (measured 17.7, 18.8, 18.8).
    EXPECT_GT(f.psnr, 17.0);
    EXPECT_GT(m.psnr, 18.3);
    EXPECT_GT(b.psnr, 18.5);
}

TEST(Bc3Encode, SmoothBlocksQualityOrderAndBounds) {
    SetError f = set_error(Bc3Quality::Fast, smooth_random);
    SetError m = set_error(Bc3Quality::Balanced, smooth_random);
    SetError b = set_error(Bc3Quality::Best, smooth_random);
    EXPECT_GE(m.psnr, f.psnr);
    EXPECT_GE(b.psnr, m.psnr);
    // Measured 40.7, 41.0, 41.5 dB; max errors 17, 18, 18.
    EXPECT_GT(f.psnr, 39.5);
    EXPECT_GT(m.psnr, 40.3);
    EXPECT_GT(b.psnr, 40.8);
    for (const SetError& e : {f, m, b}) EXPECT_LE(e.max_error, 24);
}

TEST(Bc3Encode, PremultipliedInputsAndArbitraryBytesDecodeInRange) {
    // Any 64 bytes encode without trouble, rgb > a included.
    std::mt19937 rng(99);
    for (int n = 0; n < 300; ++n) {
        Block b;
        for (auto& x : b) x = uint8_t(rng());
        for (Bc3Quality q : kQualities) EXPECT_LE(max_abs_error(b, round_trip(b, q)), 200);
    }
}

// ------------------------------------------------------------------------------------------
// Whole textures.

TEST(TextureEncoding, NamesAndParsing) {
    EXPECT_STREQ(encoding_name(Encoding::Rgba8), "rgba8");
    EXPECT_STREQ(encoding_name(Encoding::Bc3), "bc3");
    EXPECT_EQ(parse_encoding("bc3"), Encoding::Bc3);
    EXPECT_EQ(parse_encoding("rgba8"), Encoding::Rgba8);
    EXPECT_EQ(parse_encoding("BC3"), std::nullopt);
    for (Bc3Quality q : kQualities) EXPECT_EQ(parse_quality(quality_name(q)), q);
    EXPECT_EQ(parse_quality("medium"), std::nullopt);
}

TEST(TextureEncoding, EncodedSize) {
    for (std::array<uint32_t, 3> d : {std::array<uint32_t, 3>{4, 4, 1}, {256, 128, 7}, {64, 4, 3}}) {
        EXPECT_EQ(encoded_size(Encoding::Bc3, d) * 4, encoded_size(Encoding::Rgba8, d));
    }
    EXPECT_EQ(encoded_size(Encoding::Bc3, {5, 7, 3}), std::size_t(2 * 2 * 3 * 16));
    EXPECT_EQ(encoded_size(Encoding::Bc3, {1, 1, 1}), std::size_t(16));
    EXPECT_EQ(encoded_size(Encoding::Rgba8, {5, 7, 3}), std::size_t(5 * 7 * 3 * 4));
}

TEST(TextureEncoding, Rgba8IsACopy) {
    RgbaVolume v = phantom(9, 6, 4);
    WorkerPool pool(3);
    auto t = encode_texture(v, Encoding::Rgba8, Bc3Quality::Balanced, pool);
    ASSERT_TRUE(t);
    EXPECT_EQ(t->bytes, v.rgba);
    EXPECT_EQ(decode_texture(*t, pool).rgba, v.rgba);
}

TEST(TextureEncoding, ByteIdenticalForEveryThreadCount) {
    RgbaVolume v = phantom(70, 45, 9, 3);
    for (Bc3Quality q : kQualities) {
        std::vector<uint8_t> first;
        Bc3Stats first_stats;
        for (unsigned threads : {1u, 2u, 3u, 7u}) {
            WorkerPool pool(threads);
            Bc3Stats stats;
            auto t = encode_texture(v, Encoding::Bc3, q, pool, stats);
            ASSERT_TRUE(t);
            if (first.empty()) {
                first = t->bytes, first_stats = stats;
            } else {
                EXPECT_EQ(t->bytes, first) << quality_name(q) << ", " << threads << " threads";
                EXPECT_EQ(stats.transparent_blocks, first_stats.transparent_blocks);
                EXPECT_EQ(stats.constant_blocks, first_stats.constant_blocks);
            }
        }
    }
}

TEST(TextureEncoding, StatsCountFastPaths) {
    RgbaVolume v;
    v.dims = {8, 8, 2};  // 2 x 2 blocks x 2 slices
    v.rgba.assign(4 * v.voxel_count(), 0);
    for (uint32_t y = 0; y < 4; ++y)  // slice 0, block (1, 0): constant
        for (uint32_t x = 4; x < 8; ++x) v.rgba[4 * (y * 8 + x) + 0] = 9, v.rgba[4 * (y * 8 + x) + 3] = 9;
    v.rgba[4 * (64 + 5 * 8 + 1) + 3] = 50;  // slice 1, block (0, 1): one texel differs
    WorkerPool pool(2);
    Bc3Stats s;
    ASSERT_TRUE(encode_texture(v, Encoding::Bc3, Bc3Quality::Fast, pool, s));
    EXPECT_EQ(s.blocks, 8u);
    EXPECT_EQ(s.transparent_blocks, 6u);
    EXPECT_EQ(s.constant_blocks, 1u);
}

TEST(TextureEncoding, CancellationReturnsNullopt) {
    RgbaVolume v = phantom(64, 64, 8);
    RgbaVolume big = phantom(256, 256, 16);  // long enough for a progress report mid-way
    WorkerPool pool(2);
    CancelToken cancelled;
    cancelled.cancel();
    EXPECT_FALSE(encode_texture(v, Encoding::Bc3, Bc3Quality::Best, pool, &cancelled));
    EXPECT_FALSE(encode_texture(v, Encoding::Rgba8, Bc3Quality::Best, pool, &cancelled));
    // Cancelled while running, from the progress callback.
    CancelToken token;
    bool reported = false;
    auto t = encode_texture(big, Encoding::Bc3, Bc3Quality::Best, pool, &token,
                            [&](std::size_t done, std::size_t total) {
                                reported = true;
                                if (done < total) token.cancel();
                            });
    EXPECT_TRUE(reported);
    if (token.is_cancelled()) {
        EXPECT_FALSE(t);
    }
}

TEST(TextureEncoding, DimsNotMultipleOfFourRoundTrip) {
    for (std::array<uint32_t, 3> d : {std::array<uint32_t, 3>{5, 7, 3}, {1, 1, 1}, {6, 1, 2}, {1, 9, 1}}) {
        RgbaVolume v = phantom(d[0], d[1], d[2], 5);
        for (std::size_t i = 0; i < v.rgba.size(); ++i) v.rgba[i] = uint8_t((v.rgba[i] & 0xF0) | 0x08);
        WorkerPool pool(2);
        for (Bc3Quality q : kQualities) {
            auto t = encode_texture(v, Encoding::Bc3, q, pool);
            ASSERT_TRUE(t);
            EXPECT_EQ(t->dims, d);
            EXPECT_EQ(t->bytes.size(), encoded_size(Encoding::Bc3, d));
            RgbaVolume back = decode_texture(*t, pool);
            EXPECT_EQ(back.dims, d);
            ASSERT_EQ(back.rgba.size(), v.rgba.size());
        }
    }
    // One texel: the padding replicates it, so the block is constant and nearly exact.
    RgbaVolume one;
    one.dims = {1, 1, 1};
    one.rgba = {200, 100, 50, 220};
    WorkerPool pool(1);
    RgbaVolume back = decode_texture(*encode_texture(one, Encoding::Bc3, Bc3Quality::Fast, pool), pool);
    for (int c = 0; c < 4; ++c) EXPECT_LE(std::abs(back.rgba[c] - one.rgba[c]), 1);
    EXPECT_EQ(back.rgba[3], 220);
}

TEST(TextureEncoding, PhantomVolumeErrorBounds) {
    RgbaVolume v = phantom(64, 64, 16, 11);
    WorkerPool pool(2);
    double last = 0;
    const double min_psnr[3] = {38.5, 39.3, 39.8};  // measured 39.4, 40.0, 40.4
    for (int qi = 0; qi < 3; ++qi) {
        RgbaVolume back = decode_texture(*encode_texture(v, Encoding::Bc3, kQualities[qi], pool), pool);
        double sq = 0;
        int mx = 0;
        for (std::size_t i = 0; i < v.rgba.size(); ++i) {
            int e = std::abs(int(v.rgba[i]) - int(back.rgba[i]));
            sq += e * e, mx = std::max(mx, e);
        }
        double p = psnr(sq, double(v.rgba.size()));
        EXPECT_GT(p, min_psnr[qi]) << quality_name(kQualities[qi]);
        EXPECT_GE(p, last) << quality_name(kQualities[qi]);
        EXPECT_LE(mx, 40) << quality_name(kQualities[qi]);  // measured 31, 27, 29
        last = p;
    }
}

// ------------------------------------------------------------------------------------------
// KTX2.

std::vector<uint8_t> file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void put_file(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

TEST(Ktx2, RoundTripBothFormatsWithKeyValues) {
    RgbaVolume v = phantom(13, 10, 3);
    WorkerPool pool(2);
    for (Encoding e : {Encoding::Bc3, Encoding::Rgba8}) {
        EncodedTexture t = *encode_texture(v, e, Bc3Quality::Balanced, pool);
        std::string path = temp_path(std::string("round_trip_") + encoding_name(e) + ".ktx2");
        write_ktx2(t, path, {{"voltex.tf", "ct-bone"}, {"a", ""}, {"voltex.quality", "balanced"}});
        std::map<std::string, std::string> kv;
        EncodedTexture back = read_ktx2(path, &kv);
        EXPECT_EQ(back.encoding, e);
        EXPECT_EQ(back.dims, t.dims);
        EXPECT_EQ(back.bytes, t.bytes);
        EXPECT_EQ(kv["voltex.tf"], "ct-bone");
        EXPECT_EQ(kv["voltex.quality"], "balanced");
        EXPECT_EQ(kv.count("a"), 1u);
        EXPECT_EQ(kv["KTXwriter"].rfind("voltex ", 0), 0u);
        // Header fields a generic reader relies on.
        std::vector<uint8_t> f = file_bytes(path);
        auto u32 = [&](std::size_t at) { uint32_t x; std::memcpy(&x, &f[at], 4); return x; };
        auto u64 = [&](std::size_t at) { uint64_t x; std::memcpy(&x, &f[at], 8); return x; };
        EXPECT_EQ(u32(12), e == Encoding::Bc3 ? 137u : 37u);
        EXPECT_EQ(u32(20), 13u);
        EXPECT_EQ(u32(24), 10u);
        EXPECT_EQ(u32(28), 3u);
        EXPECT_EQ(u32(32), 0u);  // layerCount
        EXPECT_EQ(u32(36), 1u);  // faceCount
        EXPECT_EQ(u32(40), 1u);  // levelCount
        EXPECT_EQ(u32(44), 0u);  // supercompressionScheme
        EXPECT_EQ(u64(80) % (e == Encoding::Bc3 ? 16 : 4), 0u);
        EXPECT_EQ(u64(80) + u64(88), f.size());
        EXPECT_EQ(u64(88), u64(96));
        // The colour model of the descriptor: 130 (BC3) or 1 (RGBSDA).
        EXPECT_EQ(f[u32(48) + 12], e == Encoding::Bc3 ? 130 : 1);
        EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    }
}

class Ktx2Malformed : public ::testing::Test {
protected:
    void SetUp() override {
        RgbaVolume v = phantom(8, 8, 2);
        WorkerPool pool(1);
        path_ = temp_path("malformed.ktx2");
        write_ktx2(*encode_texture(v, Encoding::Bc3, Bc3Quality::Fast, pool), path_);
        good_ = file_bytes(path_);
    }
    void expect_error(const std::vector<uint8_t>& bytes, const std::string& what) {
        put_file(path_, bytes);
        try {
            read_ktx2(path_);
            ADD_FAILURE() << what << ": no error";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).rfind(path_ + ": ", 0), 0u) << e.what();
        }
    }
    void set32(std::vector<uint8_t>& b, std::size_t at, uint32_t v) { std::memcpy(&b[at], &v, 4); }
    void set64(std::vector<uint8_t>& b, std::size_t at, uint64_t v) { std::memcpy(&b[at], &v, 8); }
    std::string path_;
    std::vector<uint8_t> good_;
};

TEST_F(Ktx2Malformed, Truncated) {
    for (std::size_t n : {std::size_t(0), std::size_t(11), std::size_t(79), std::size_t(120), good_.size() - 1}) {
        expect_error(std::vector<uint8_t>(good_.begin(), good_.begin() + std::ptrdiff_t(n)),
                     "truncated to " + std::to_string(n));
    }
}

TEST_F(Ktx2Malformed, BadIdentifier) {
    auto b = good_;
    b[1] = 'Q';
    expect_error(b, "identifier");
}

TEST_F(Ktx2Malformed, LyingLevelSize) {
    auto b = good_;
    set64(b, 88, 16), set64(b, 96, 16);
    expect_error(b, "level smaller than the dims need");
    b = good_;
    set64(b, 80, uint64_t(1) << 62);
    expect_error(b, "level offset far past the end");
    b = good_;
    set64(b, 88, ~uint64_t(0)), set64(b, 96, ~uint64_t(0));
    expect_error(b, "level length huge");
}

TEST_F(Ktx2Malformed, AbsurdDims) {
    auto b = good_;
    set32(b, 20, 1u << 30);
    expect_error(b, "width 2^30");
    b = good_;
    set32(b, 20, 0);
    expect_error(b, "width 0");
    b = good_;
    set32(b, 28, 4000);  // plausible, but the level no longer matches
    expect_error(b, "depth disagrees with level size");
}

TEST_F(Ktx2Malformed, OtherFields) {
    auto b = good_;
    set32(b, 12, 43);  // R8G8B8A8_SRGB
    expect_error(b, "vkFormat");
    b = good_;
    set32(b, 44, 2);
    expect_error(b, "supercompression");
    b = good_;
    set32(b, 52, 0xFFFFFF00u);
    expect_error(b, "dfd length");
    b = good_;
    set32(b, 60, 0xFFFFFF00u);
    expect_error(b, "kvd length");
    b = good_;
    set32(b, 40, 3);
    expect_error(b, "level count");
    b = good_;
    b[good_[48] + 12] = 1;  // colour model RGBSDA with vkFormat BC3
    expect_error(b, "colour model");
    b = good_;
    std::size_t kvd = good_[56] | good_[57] << 8;
    set32(b, kvd, 5000);  // key/value entry longer than the data
    expect_error(b, "key/value length");
}

TEST(Ktx2, MissingFileAndBadKeys) {
    EXPECT_THROW(read_ktx2(temp_path("does_not_exist.ktx2")), Error);
    EncodedTexture t;
    t.encoding = Encoding::Rgba8;
    t.dims = {1, 1, 1};
    t.bytes = {1, 2, 3, 4};
    EXPECT_THROW(write_ktx2(t, temp_path("bad_key.ktx2"), {{"", "x"}}), Error);
    t.bytes.pop_back();
    EXPECT_THROW(write_ktx2(t, temp_path("bad_size.ktx2")), Error);
}

// ------------------------------------------------------------------------------------------
// Peers and the benchmark.

TEST(Peers, SameLayoutAsOurs) {
    RgbaVolume v = phantom(20, 12, 2, 4);
    WorkerPool pool(2);
    for (PeerEncoder p : {PeerEncoder::StbNormal, PeerEncoder::StbHighQual, PeerEncoder::SquishRangeFit,
                          PeerEncoder::SquishClusterFit}) {
        EXPECT_NE(std::string(peer_name(p)), "?");
        if (!peers_available()) {
            EXPECT_ANY_THROW(encode_with_peer(v, p, pool));
            continue;
        }
        EncodedTexture t = encode_with_peer(v, p, pool);
        ASSERT_EQ(t.bytes.size(), encoded_size(Encoding::Bc3, v.dims));
        RgbaVolume back = decode_texture(t, pool);
        double sq = 0;
        for (std::size_t i = 0; i < v.rgba.size(); ++i) {
            double e = double(v.rgba[i]) - double(back.rgba[i]);
            sq += e * e;
        }
        EXPECT_GT(psnr(sq, double(v.rgba.size())), 30.0) << peer_name(p);
    }
}

TEST(CodecBenchmark, MeasuresOurEncoder) {
    RgbaVolume v = phantom(32, 32, 4, 8);
    CodecMeasurement m = measure_codec(v, Bc3Quality::Balanced, 2, 5);
    EXPECT_GT(m.seconds_median, 0);
    EXPECT_GT(m.mvoxels_per_s, 0);
    EXPECT_GT(m.psnr_rgba, 30);
    EXPECT_LE(m.psnr_rgba_nonconst, m.psnr_rgba);  // constant blocks are (nearly) exact
    EXPECT_GT(m.max_error, 0);
    EXPECT_GT(m.fast_path_share, 0);
    EXPECT_LT(m.fast_path_share, 1);
}

}  // namespace
}  // namespace voltex

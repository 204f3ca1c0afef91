// BC3 without visible loss: what compositing sums must survive the encoder, block by block
// (gray stays gray, block means are kept, low opacity is exact under either decoder
// rounding), the straight colour that bc3 stores, and the composited picture of real CT and
// MRI at the default settings against RGBA8 and the reference. Bounds are stated with the
// values measured on lavapipe (Mesa 22.3).
#include <array>
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "classify/classify.h"
#include "codec/bc3_block.h"
#include "codec/bc3_gray_endpoints.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "scene_support.h"
#include "test_support.h"
#include "util/colour_error.h"
#include "util/png_io.h"
#include "volume/phantoms.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

using namespace voltex;
using namespace voltex::test;

namespace {

using Block = std::array<uint8_t, 64>;
constexpr Bc3Quality kQualities[] = {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best};
constexpr bc::Rounding kRoundings[] = {bc::Rounding::Nearest, bc::Rounding::Truncate};
const char* rounding_name(bc::Rounding r) { return r == bc::Rounding::Nearest ? "nearest" : "truncate"; }

Block decode(const Block& in, Bc3Quality q, bc::Rounding r) {
    uint8_t c[16];
    encode_bc3_block(in.data(), c, q);
    Block out;
    decode_bc3_block(c, out.data(), r);
    return out;
}

// Gray blocks as straight colour at low opacity shows them: ramps along x, y and the
// diagonal of every slope from 1 to 24 levels per texel, ramps with noise, two-level edges,
// at random base levels, each with opacity 1..8.
std::vector<Block> gray_zoo() {
    std::mt19937 rng(11);
    std::vector<Block> zoo;
    for (int kind = 0; kind < 4; ++kind)
        for (int slope = 1; slope <= 24; ++slope)
            for (int rep = 0; rep < 24; ++rep) {
                Block b;
                const int base = int(rng() % 256);
                const int alpha = 1 + int(rng() % 8);
                for (int i = 0; i < 16; ++i) {
                    const int x = i % 4, y = i / 4;
                    int v = kind == 0 ? base + slope * x
                          : kind == 1 ? base + slope * y
                          : kind == 2 ? base + slope * (x + y) / 2
                                      : (x + y < 4 ? base : base + 3 * slope);
                    v += int(rng() % 3) - 1;
                    v = std::clamp(v, 0, 255);
                    b[4 * i] = b[4 * i + 1] = b[4 * i + 2] = uint8_t(v);
                    b[4 * i + 3] = uint8_t(alpha);
                }
                zoo.push_back(b);
            }
    return zoo;
}

// Mean of channel c over a block.
double block_mean(const Block& b, int c) {
    double s = 0;
    for (int i = 0; i < 16; ++i) s += b[4 * i + c];
    return s / 16;
}

}  // namespace

// Gray in, gray out: red and blue decode alike texel by texel (they share 5 bits), and each
// block's mean green is within 1.6 levels of its mean red (measured 1.5 at worst: the 6-bit
// grid does not hold every 5-bit value; 1.63 with the general fit and the gray correction
// before gray blocks had a fit of their own) and within 0.05 over the zoo (measured 0.023 at
// most). Before any of this, the squared-error fit put each block's green on its own grid.
TEST(Bc3Fidelity, GrayBlocksDecodeGray) {
    const std::vector<Block> zoo = gray_zoo();
    for (Bc3Quality q : kQualities)
        for (bc::Rounding r : kRoundings) {
            double worst = 0, sum = 0;
            for (const Block& b : zoo) {
                const Block out = decode(b, q, r);
                for (int i = 0; i < 16; ++i) ASSERT_EQ(out[4 * i], out[4 * i + 2]) << "red and blue must agree";
                const double d = block_mean(out, 1) - block_mean(out, 0);
                worst = std::max(worst, std::abs(d));
                sum += d;
            }
            const double mean = sum / double(zoo.size());
            std::cout << quality_name(q) << ", " << rounding_name(r) << ": mean G - R per block at most " << worst
                      << ", over the zoo " << mean << "\n";
            EXPECT_LE(worst, 1.6) << quality_name(q) << ", " << rounding_name(r);
            EXPECT_LE(std::abs(mean), 0.05) << quality_name(q) << ", " << rounding_name(r);
        }
}

namespace {

// The squared RGB error of a colour half on a gray block, decoded by rounding to nearest.
int half_error(const Block& in, const uint8_t colour[8]) {
    const uint16_t c0 = uint16_t(colour[0] | colour[1] << 8), c1 = uint16_t(colour[2] | colour[3] << 8);
    const bc::ColourPalette p = bc::colour_palette(c0, c1);
    const uint32_t idx = uint32_t(colour[4] | colour[5] << 8 | colour[6] << 16 | uint32_t(colour[7]) << 24);
    int e = 0;
    for (int i = 0; i < 16; ++i) {
        const int k = (idx >> (2 * i)) & 3;
        const int dr = in[4 * i] - p.r[k], dg = in[4 * i + 1] - p.g[k], db = in[4 * i + 2] - p.b[k];
        e += dr * dr + dg * dg + db * db;
    }
    return e;
}

}  // namespace

// Gray blocks have a fit of their own (bc3_gray_endpoints.h): the red codes searched in a
// window, each pair scored exactly from thresholds, the greens then picked to keep the mean.
// On the gray zoo (ramps of up to 24 levels a texel, clamped at 0 and 255, and edges: harder
// than real blocks), against the same pipeline tried on every one of the 528 red code pairs,
// the summed squared error is at most 15% above that optimum for best (measured 10.9%), 30%
// for balanced (25.2%) and 85% for fast (78.4%), and every level is below the general fit
// followed by keep_gray, what gray blocks had before (measured 0.85x best, 0.91x balanced,
// 0.97x fast).
TEST(Bc3Fidelity, GrayFitComesNearItsOptimum) {
    double total[3] = {0, 0, 0}, general[3] = {0, 0, 0}, optimum = 0;
    for (const Block& b : gray_zoo()) {
        bc::Block blk;
        bc::scalar::load_block(b.data(), blk);
        if (blk.lo[0] == blk.hi[0]) continue;  // constant colour: the single-colour tables
        uint8_t out[8];
        bc::encode_colour_gray<Bc3Quality::Fast>(blk, out), total[0] += half_error(b, out);
        bc::encode_colour_gray<Bc3Quality::Balanced>(blk, out), total[1] += half_error(b, out);
        bc::encode_colour_gray<Bc3Quality::Best>(blk, out), total[2] += half_error(b, out);
        bc::encode_colour<Bc3Quality::Fast>(blk, out), bc::keep_gray(out), general[0] += half_error(b, out);
        bc::encode_colour<Bc3Quality::Balanced>(blk, out), bc::keep_gray(out), general[1] += half_error(b, out);
        bc::encode_colour<Bc3Quality::Best>(blk, out), bc::keep_gray(out), general[2] += half_error(b, out);
        int least = 1 << 30;
        for (int r0 = 0; r0 < 32; ++r0)
            for (int r1 = 0; r1 <= r0; ++r1) {
                bc::GrayIndices gi;
                bc::gray_fit(blk, r0, r1, gi);
                int g0, g1;
                bc::gray_green_codes(r0, r1, gi.count, g0, g1);
                bc::write_colour(out, bc::pack565(r0, g0, r0), bc::pack565(r1, g1, r1), bc::scalar::pack2(gi.ix));
                least = std::min(least, half_error(b, out));
            }
        optimum += least;
    }
    for (int q = 0; q < 3; ++q)
        std::cout << quality_name(kQualities[q]) << ": " << total[q] / optimum << " x the optimum, "
                  << total[q] / general[q] << " x the general fit\n";
    EXPECT_LE(total[2], 1.15 * optimum);
    EXPECT_LE(total[1], 1.30 * optimum);
    EXPECT_LE(total[0], 1.85 * optimum);
    for (int q = 0; q < 3; ++q) EXPECT_LT(total[q], general[q]) << quality_name(kQualities[q]);
}

// A block's mean colour is what a ray crossing it sums. Classified blocks hold colours of a
// TF's colour map along a smooth scalar: here a ramp between two random colours, sampled by
// a gradient of up to 12 levels per texel with noise. Bounds: block means off by 1.1 levels
// per channel on average (measured 0.62 best, 0.84 balanced, 1.0 fast) and no bias over the
// zoo beyond 0.1 levels on a decoder that rounds to nearest (measured 0.074 at most; with
// endpoint ties all rounded down it was -0.3) or 0.25 on one that truncates (measured -0.21:
// it takes a third of a level off the interpolated texels of any fit made for rounding).
TEST(Bc3Fidelity, BlockMeansAreKept) {
    std::mt19937 rng(5);
    std::vector<Block> zoo;
    for (int n = 0; n < 4000; ++n) {
        Block b;
        int c0[3], c1[3];
        for (int c = 0; c < 3; ++c) c0[c] = int(rng() % 256), c1[c] = int(rng() % 256);
        const double base = double(rng() % 1000) / 1000.0;
        const double sx = (int(rng() % 25) - 12) / 255.0, sy = (int(rng() % 25) - 12) / 255.0;
        for (int i = 0; i < 16; ++i) {
            const double t = std::clamp(base + sx * (i % 4) + sy * (i / 4) + (int(rng() % 5) - 2) / 255.0, 0.0, 1.0);
            for (int c = 0; c < 3; ++c) b[4 * i + c] = uint8_t(std::lround(c0[c] + (c1[c] - c0[c]) * t));
            b[4 * i + 3] = 200;
        }
        zoo.push_back(b);
    }
    for (Bc3Quality q : kQualities)
        for (bc::Rounding r : kRoundings) {
            double mean_abs = 0, bias[3] = {0, 0, 0};
            for (const Block& b : zoo) {
                const Block out = decode(b, q, r);
                for (int c = 0; c < 3; ++c) {
                    const double d = block_mean(out, c) - block_mean(b, c);
                    mean_abs += std::abs(d) / double(3 * zoo.size());
                    bias[c] += d / double(zoo.size());
                }
            }
            std::cout << quality_name(q) << ", " << rounding_name(r) << ": block means off by " << mean_abs
                      << " on average, bias " << bias[0] << " " << bias[1] << " " << bias[2] << "\n";
            EXPECT_LE(mean_abs, 1.1) << quality_name(q) << ", " << rounding_name(r);
            for (double b : bias) EXPECT_LE(std::abs(b), r == bc::Rounding::Nearest ? 0.1 : 0.25) << quality_name(q) << ", " << rounding_name(r);
        }
}

// Opacity a few levels above zero (skin in a CT) is exact whatever the decoder: a block whose
// opacities span at most 7 levels takes a palette of whole steps. Before, a truncating
// decoder (lavapipe) took a level off a third of them: skin at 3/255 lost a third of its
// opacity on every interpolated texel.
TEST(Bc3Fidelity, SmallOpacityRangesAreExactForEveryDecoder) {
    std::mt19937 rng(3);
    for (int lo : {0, 1, 2, 3, 5, 9, 17, 100, 247, 248, 250, 255})
        for (int span = 0; span <= 7; ++span)
            for (int rep = 0; rep < 8; ++rep) {
                Block b;
                for (int i = 0; i < 16; ++i) {
                    b[4 * i] = uint8_t(rng()), b[4 * i + 1] = uint8_t(rng()), b[4 * i + 2] = uint8_t(rng());
                    b[4 * i + 3] = uint8_t(std::min(255, lo + int(rng() % uint32_t(span + 1))));
                }
                for (Bc3Quality q : kQualities)
                    for (bc::Rounding r : kRoundings) {
                        const Block out = decode(b, q, r);
                        for (int i = 0; i < 16; ++i)
                            ASSERT_EQ(out[4 * i + 3], b[4 * i + 3])
                                << "opacities " << lo << ".." << lo + span << ", " << quality_name(q) << ", "
                                << rounding_name(r);
                    }
            }
}

// bc3 stores straight colour: a visible voxel surrounded by peers of its opacity keeps the
// TF's colour; a transparent voxel next to visible ones takes their colour (so filtering
// toward it mixes in no colour that is not shown); a faint voxel next to opaque ones takes
// mostly theirs (the filtered product of colour and opacity is then close to the filtered
// premultiplied colour); one with nothing visible near is never seen: zero in a 4x4 tile of
// such voxels (an all-zero block), the tile's mean seen colour in a tile with seen ones.
TEST(Bc3Fidelity, StraightColourIsDefinedWhereTheFilterReachesIt) {
    WorkerPool pool(2);
    // Values 0 (transparent), 1 (faint red), 2 (opaque blue) in a row of three 4-voxel tiles:
    // 0 0 0 0 | 0 0 1 2 | 2 2 2 2.
    const std::vector<float> values = {0, 0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2};
    const Volume v = volume_of({12, 1, 1}, VoxelType::U8, values);
    TransferFunction tf = parse_transfer_function(R"({"space": "data",
        "color": [[0, 0, 1, 0], [0.5, 0, 1, 0], [1, 1, 0, 0], [1.5, 1, 0, 0], [2, 0, 0, 1]],
        "opacity": [[0, 0], [0.5, 0], [1, 0.012], [1.5, 0.012], [2, 0.8]]})",
                                                  "test TF");
    const RgbaVolume s = classify_straight(v, tf, pool);
    auto px = [&](uint32_t x) { return s.texel(x, 0, 0); };
    // Opaque blue among opaque blue: its own colour.
    EXPECT_EQ(px(9)[2], 255);
    EXPECT_EQ(px(9)[0], 0);
    EXPECT_EQ(px(9)[3], 204);
    // Transparent next to faint red: red (not the TF's green at 0).
    EXPECT_EQ(px(5)[3], 0);
    EXPECT_EQ(px(5)[0], 255);
    EXPECT_EQ(px(5)[1], 0);
    // Faint red (3/255) next to opaque blue: blue outweighs its own red (own weight 48 x 3,
    // blue's 204), as in premultiplied filtering.
    EXPECT_EQ(px(6)[3], 3);
    EXPECT_GT(px(6)[2], 128);
    EXPECT_LT(px(6)[0], 128);
    // Nothing visible near, in a tile of such voxels: zero.
    for (uint32_t x = 0; x < 4; ++x)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(px(x)[c], 0) << "x " << x << ", channel " << c;
    // Nothing visible near, in a tile with seen voxels: their mean colour, still transparent.
    EXPECT_EQ(px(4)[3], 0);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(px(4)[c], (px(5)[c] + px(6)[c] + px(7)[c] + 1) / 3) << "channel " << c;
}

namespace {

struct Picture {
    Rgba8Image image;
    std::vector<float> rgb;
};

Picture render(VulkanContext& ctx, const PreparedScene& s, WorkerPool& pool, const std::string& name) {
    Picture p;
    p.image = render_headless(ctx, s, pool).picture;
    p.rgb = rgb_from_rgba8(p.image);
    write_png_rgba8(output_dir() + "/" + name + ".png", p.image);
    return p;
}

struct Fidelity {
    ColourError vs_rgba8;
    ImageDiff rgba8, bc3;  // each against the reference
    ColourError rgba8_bias, bc3_bias;
};

// The volume at the defaults (balanced, spacing 0.5, framebuffer auto, no shading) as rgba8
// and bc3, each against the reference (the TF at the voxels in double precision), and bc3
// against rgba8.
Fidelity measure(VulkanContext& ctx, const Volume& vol, const std::string& tf, const CameraParams& cam,
                 const std::string& name, double rescale_intercept = 0) {
    WorkerPool pool(2);
    RenderSpec r;
    r.width = r.height = 128;
    Picture pic[2];
    std::vector<float> ref_rgb;
    Fidelity f;
    for (int k = 0; k < 2; ++k) {
        VolumeSpec spec;
        spec.tf = tf;
        spec.rescale_intercept = rescale_intercept;
        spec.encoding = k ? Encoding::Bc3 : Encoding::Rgba8;
        PreparedScene s = scene_of(spec, vol, cam, r, pool);
        pic[k] = render(ctx, s, pool, name + (k ? "_bc3" : "_rgba8"));
        if (k == 0) {
            ReferenceImage ref = render_scene_reference(s, scene_camera(s), 0.1, pool);
            ref_rgb.assign(ref.rgb.begin(), ref.rgb.end());
        }
        (k ? f.bc3 : f.rgba8) = compare_images(pic[k].rgb, ref_rgb, r.width, r.height);
        (k ? f.bc3_bias : f.rgba8_bias) = colour_error(pic[k].rgb, ref_rgb, r.background);
    }
    f.vs_rgba8 = colour_error(pic[1].rgb, pic[0].rgb, r.background);
    std::cout << name << ": rgba8 " << f.rgba8.psnr << " dB, bc3 " << f.bc3.psnr << " dB against the reference; bc3 - rgba8 bias "
              << f.vs_rgba8.bias[0] << " " << f.vs_rgba8.bias[1] << " " << f.vs_rgba8.bias[2] << ", chroma "
              << f.vs_rgba8.chroma_gr << " " << f.vs_rgba8.chroma_gb << "; bc3 bias against the reference "
              << f.bc3_bias.bias[0] << " " << f.bc3_bias.bias[1] << " " << f.bc3_bias.bias[2] << "\n";
    return f;
}

CameraParams side_view() {
    CameraParams cam;
    cam.azimuth_deg = -60;
    cam.elevation_deg = 15;
    return cam;
}

// rgba8 is not the truth here: its premultiplied bytes round the colour of faint voxels
// (a gray of 0.3 at opacity 1/255 stores colour 0), which makes the CT picture 0.45/255
// brighter than the reference, so bc3 is held to the reference within 1/255 per channel and
// to rgba8 within 1.25/255 (measured 1.02 on the CT crop, 0.23 on the MRI crop).
void expect_no_cast(const Fidelity& f, const std::string& name) {
    EXPECT_LE(f.vs_rgba8.chroma_gr, 0.5) << name;
    EXPECT_LE(f.vs_rgba8.chroma_gb, 0.5) << name;
    for (double b : f.vs_rgba8.bias) EXPECT_LE(std::abs(b), 1.0) << name;
    for (double b : f.bc3_bias.bias) EXPECT_LE(std::abs(b), 1.0) << name;
}

}  // namespace

// A grayscale TF on 16-bit CT and on MRI at the defaults: bc3 against rgba8 at most 0.5/255
// mean chroma (|G-R|, |G-B|) and 1/255 of mean bias in every channel, and bc3 within 1/255
// of the reference in every channel's mean. Measured on lavapipe (2026-12-18, with the gray
// fit): CT head crop chroma 0.28 against rgba8, bias -0.84 / -0.85 / -0.84 against rgba8 and
// -0.50 / -0.51 / -0.50 against the reference; MRI brain crop chroma 0.41, bias -0.56 / -0.53
// / -0.56 and -0.68 / -0.65 / -0.68; InVesalius cranium crop chroma 0.25, bias -0.78 / -0.82
// / -0.78 and -0.59 / -0.63 / -0.59 (before any of this work: a green cast of 5/255 over the
// foreground, red and blue 6.9/255 dark).
TEST(Bc3Fidelity, GrayscaleCtAndMriHaveNoCast) {
    VOLTEX_REQUIRE(std::filesystem::exists(shared_data("CThead_256x256x113_int16be.raw.gz")), "../shared/data/CThead");
    auto ctx = make_context();
    const Volume ct = crop(shared_cthead(), {64, 48, 24}, {128, 128, 64});
    expect_no_cast(measure(*ctx, ct, "grayscale", side_view(), "ct_grayscale", -1024), "CT head, grayscale");
    VOLTEX_REQUIRE(std::filesystem::exists(mri_brain()), mri_brain());
    const Volume mri = crop(read_volume(mri_brain(), ReadOptions{}), {40, 40, 40}, {96, 96, 64});
    expect_no_cast(measure(*ctx, mri, "grayscale", side_view(), "mri_grayscale"), "MRI brain, grayscale");
    // A CT from outside ../shared (Debian's invesalius-examples, extracted at configure time):
    // Hounsfield units with negative values, 0.96 x 0.96 x 1.5 mm voxels.
    const std::string cranium = std::string(VOLTEX_BINARY_DIR) + "/data/invesalius_cranium_256x256x108_int16le.raw";
    VOLTEX_REQUIRE(std::filesystem::exists(cranium), cranium << " (package invesalius-examples)");
    RawOptions o;
    o.dims = {256, 256, 108};
    o.type = VoxelType::I16;
    o.spacing = {0.9570312, 0.9570312, 1.5};
    const Volume cr = crop(read_volume(cranium, ReadOptions{o}), {64, 64, 22}, {128, 128, 64});
    expect_no_cast(measure(*ctx, cr, "grayscale", side_view(), "cranium_grayscale"), "InVesalius cranium, grayscale");
    expect_no_validation_messages(*ctx);
}

// Skin at opacity 1-3/255 in front of bone (ct-bone on the CT head): bc3 at least 38 dB
// against the reference and no worse than rgba8 by more than 1 dB; every channel's mean within
// 1.25/255 of the reference. Measured on lavapipe: rgba8 37.1 dB, bc3 46.0 dB (bc3 beats rgba8:
// its straight colour keeps the hue of faint skin, which rgba8's premultiplied bytes round to
// a few levels); before, bc3 was 27.9 dB.
TEST(Bc3Fidelity, FaintSkinKeepsItsColour) {
    VOLTEX_REQUIRE(std::filesystem::exists(shared_data("CThead_256x256x113_int16be.raw.gz")), "../shared/data/CThead");
    auto ctx = make_context();
    Volume ct = crop(shared_cthead(), {32, 32, 16}, {192, 192, 80});
    const Fidelity f = measure(*ctx, ct, "ct-bone", side_view(), "ct_bone", -1024);  // Hounsfield units
    EXPECT_GE(f.bc3.psnr, 38.0);
    EXPECT_GE(f.bc3.psnr, f.rgba8.psnr - 1.0);
    for (double b : f.bc3_bias.bias) EXPECT_LE(std::abs(b), 1.25);  // measured 0.03 / -0.57 / -1.02
    expect_no_validation_messages(*ctx);
}

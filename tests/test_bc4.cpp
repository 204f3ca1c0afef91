// BC4: the block codec against the decoder, the SSE2 kernels against the scalar ones, thread
// counts, and what the device makes of the blocks.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "codec/bc4_block.h"
#include "gpu/texel_probe.h"
#include "gpu/texture_upload.h"
#include "test_support.h"
#include "util/worker_pool.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

void bc4_scalar_reference_encode(const uint16_t* values, uint32_t w, uint32_t h, uint32_t d, int quality,
                                 uint8_t* out, uint64_t* constant);

namespace voltex {
namespace {

// Blocks of every kind the encoder branches on: constant, two values, ramps, noise, narrow
// ranges, 0 and 255 beside others (6-value mode), in a width and height that leave partial
// blocks.
ScalarTexels scalar_zoo() {
    ScalarTexels s;
    s.dims = {4 * 29 + 3, 4 * 17 + 2, 4};
    s.values.resize(s.voxel_count());
    std::mt19937 rng(5);
    auto u = [&](int n) { return int(rng() % unsigned(n)); };
    for (uint32_t z = 0; z < s.dims[2]; ++z)
        for (uint32_t by = 0; 4 * by < s.dims[1]; ++by)
            for (uint32_t bx = 0; 4 * bx < s.dims[0]; ++bx) {
                const int kind = u(7), base = u(256), spread = 1 + u(kind == 4 ? 6 : 256);
                for (uint32_t i = 0; i < 16; ++i) {
                    const uint32_t x = 4 * bx + i % 4, y = 4 * by + i / 4;
                    if (x >= s.dims[0] || y >= s.dims[1]) continue;
                    int v = std::clamp(base + u(spread) - spread / 2, 0, 255);
                    switch (kind) {
                    case 0: v = base; break;
                    case 1: v = i % 2 ? base : 255 - base; break;
                    case 2: v = int(17 * i); break;
                    case 3: v = u(256); break;
                    case 5: v = i % 5 == 0 ? 0 : i % 7 == 0 ? 255 : v; break;
                    default: break;
                    }
                    s.values[(std::size_t(z) * s.dims[1] + y) * s.dims[0] + x] =
                        uint16_t(std::clamp(v * 257 + u(257) - 128, 0, 65535));
                }
            }
    return s;
}

double rms_error_8bit(const ScalarTexels& a, const ScalarTexels& decoded) {
    double e = 0;
    for (std::size_t i = 0; i < a.values.size(); ++i) {
        double d = double(to_unorm8(a.values[i])) - double(decoded.values[i]) / 257.0;
        e += d * d;
    }
    return std::sqrt(e / double(a.values.size()));
}

}  // namespace

TEST(Bc4, ConstantBlocksAreExactAndOtherBlocksClose) {
    WorkerPool pool(2);
    ScalarTexels s = scalar_zoo();
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best}) {
        EncodedTexture t = *encode_scalar_texture(s, Encoding::Bc4, q, pool);
        EXPECT_EQ(t.bytes.size(), encoded_size(Encoding::Bc4, s.dims));
        ScalarTexels back = decode_scalar_texture(t, pool);
        const double rms = rms_error_8bit(s, back);
        std::cout << quality_name(q) << ": RMS error " << rms << " of 255 on the zoo\n";
        // Bound: the zoo's noise blocks span 0..255 with 8 levels, a step of 36 (RMS of a
        // uniform error over a step: 10.5); the rest are far better. Measured 4.9 to 5.6.
        EXPECT_LT(rms, 8.0) << quality_name(q);
    }
    // One value everywhere: exact.
    ScalarTexels flat;
    flat.dims = {9, 7, 2};
    flat.values.assign(flat.voxel_count(), 200 * 257);
    ScalarTexels back = decode_scalar_texture(*encode_scalar_texture(flat, Encoding::Bc4, Bc3Quality::Fast, pool), pool);
    for (uint16_t v : back.values) EXPECT_EQ(v, 200 * 257);
}

TEST(Bc4, BetterQualityIsNotWorse) {
    WorkerPool pool(2);
    ScalarTexels s = scalar_zoo();
    double last = 1e9;
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best}) {
        double rms = rms_error_8bit(s, decode_scalar_texture(*encode_scalar_texture(s, Encoding::Bc4, q, pool), pool));
        EXPECT_LE(rms, last + 1e-9) << quality_name(q);
        last = rms;
    }
}

TEST(Bc4, SseMatchesScalarAndThreadCountsAgree) {
    ScalarTexels zoo = scalar_zoo();
    std::vector<ScalarTexels> inputs = {zoo};
    if (std::filesystem::exists(test::mri_brain())) {
        Volume brain = read_volume(test::mri_brain(), ReadOptions{});
        Volume slab = crop(brain, {0, 0, brain.dims[2] / 2 - 4}, {brain.dims[0], brain.dims[1], 8});
        ScalarTexels s;
        s.dims = slab.dims;
        for (float v : values_of(slab)) s.values.push_back(uint16_t(std::lround(v * 257.0)));
        inputs.push_back(std::move(s));
    }
    for (const ScalarTexels& s : inputs)
        for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best}) {
            std::vector<uint8_t> scalar(encoded_size(Encoding::Bc4, s.dims));
            uint64_t scalar_constant = 0;
            bc4_scalar_reference_encode(s.values.data(), s.dims[0], s.dims[1], s.dims[2], int(q), scalar.data(),
                                        &scalar_constant);
            for (unsigned threads : {1u, 2u, 3u, 7u}) {
                WorkerPool pool(threads);
                std::vector<uint8_t> simd(scalar.size());
                uint64_t constant = 0;
                ASSERT_TRUE(encode_bc4_volume(s, q, pool, simd.data(), &constant));
                EXPECT_EQ(simd, scalar) << quality_name(q) << ", " << threads << " threads, " << s.dims[0] << "x"
                                        << s.dims[1] << "x" << s.dims[2];
                EXPECT_EQ(constant, scalar_constant);
            }
        }
}

// The device decodes our blocks as our decoder does within 1/255 (decoders may round the
// interpolants either way: lavapipe's BC4 differs by up to 1 from rounding to nearest and
// by up to 2 from truncating), and BC4 images are 1/8 of RGBA8 and 1/2 of R8
// (VkMemoryRequirements) for dims that are multiples of 4.
TEST(Bc4, DeviceDecodesWhatWeDecodeAndTakesAnEighthOfRgba8) {
    auto ctx = test::make_context();
    WorkerPool pool(2);
    ScalarTexels s = scalar_zoo();
    EncodedTexture t = *encode_scalar_texture(s, Encoding::Bc4, Bc3Quality::Balanced, pool);
    ScalarTexels cpu = decode_scalar_texture(t, pool);
    GpuImage img = upload_volume_texture(*ctx, t, "bc4 probe");
    std::vector<float> gpu = fetch_texels(*ctx, img);
    ASSERT_EQ(gpu.size(), 4 * cpu.values.size());
    double worst = 0, worst_truncating = 0;
    std::vector<uint8_t> truncated(16);
    ScalarTexels trunc = cpu;  // the same blocks through a decoder that truncates the interpolants
    {
        const uint32_t bw = (s.dims[0] + 3) / 4, bh = (s.dims[1] + 3) / 4;
        for (uint32_t z = 0; z < s.dims[2]; ++z)
            for (uint32_t by = 0; by < bh; ++by)
                for (uint32_t bx = 0; bx < bw; ++bx) {
                    decode_bc4_block(t.bytes.data() + 8 * ((std::size_t(z) * bh + by) * bw + bx), truncated.data(),
                                     bc::Rounding::Truncate);
                    for (uint32_t i = 0; i < 16; ++i) {
                        const uint32_t x = 4 * bx + i % 4, y = 4 * by + i / 4;
                        if (x < s.dims[0] && y < s.dims[1])
                            trunc.values[(std::size_t(z) * s.dims[1] + y) * s.dims[0] + x] = uint16_t(truncated[i] * 257);
                    }
                }
    }
    for (std::size_t i = 0; i < cpu.values.size(); ++i) {
        worst = std::max(worst, std::abs(double(gpu[4 * i]) * 255.0 - cpu.values[i] / 257.0));
        worst_truncating = std::max(worst_truncating, std::abs(double(gpu[4 * i]) * 255.0 - trunc.values[i] / 257.0));
    }
    std::cout << "largest GPU-CPU difference " << worst << "/255 (against a truncating decoder " << worst_truncating
              << "/255)\n";
    EXPECT_LE(worst, 1.0 + 1e-3);
    for (std::array<uint32_t, 3> dims : {std::array<uint32_t, 3>{128, 128, 64}, {256, 64, 16}}) {
        const auto rgba = image_requirements(*ctx, volume_image_desc(Encoding::Rgba8, dims)).size;
        const auto r8 = image_requirements(*ctx, volume_image_desc(Encoding::R8, dims)).size;
        const auto bc4 = image_requirements(*ctx, volume_image_desc(Encoding::Bc4, dims)).size;
        EXPECT_EQ(rgba, 8 * bc4);
        EXPECT_EQ(r8, 2 * bc4);
    }
    test::expect_no_validation_messages(*ctx);
}

}  // namespace voltex

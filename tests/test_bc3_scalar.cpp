// The SSE2 kernels of the BC3 encoder write exactly the bytes of the portable scalar ones
// (built a second time into this binary, see bc3_scalar_reference.cpp), for every quality,
// on synthetic blocks of every kind the kernels branch on and on a real classified volume.
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "classify/classify.h"
#include "classify/transfer_function.h"
#include "codec/bc3_block.h"
#include "util/worker_pool.h"
#include "test_support.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

void bc3_scalar_reference_encode(const uint8_t* rgba, uint32_t w, uint32_t h, uint32_t d, int quality,
                                 uint8_t* out, uint64_t* transparent, uint64_t* constant);

namespace voltex {
namespace {

void expect_same_as_scalar(const RgbaVolume& v, const std::string& what) {
    WorkerPool pool(2);
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best}) {
        std::vector<uint8_t> simd(encoded_size(Encoding::Bc3, v.dims)), scalar(simd.size());
        Bc3Stats stats;
        encode_bc3_volume(v, q, pool, simd.data(), &stats);
        uint64_t transparent = 0, constant = 0;
        bc3_scalar_reference_encode(v.rgba.data(), v.dims[0], v.dims[1], v.dims[2], int(q), scalar.data(),
                                    &transparent, &constant);
        std::size_t first = 0;
        while (first < simd.size() && simd[first] == scalar[first]) ++first;
        EXPECT_EQ(first, simd.size()) << what << ", " << quality_name(q) << ": first difference in block "
                                      << first / 16;
        EXPECT_EQ(stats.transparent_blocks, transparent) << what << ", " << quality_name(q);
        EXPECT_EQ(stats.constant_blocks, constant) << what << ", " << quality_name(q);
    }
}

// One 4x4 block of each kind in turn: random bytes, narrow boxes, alpha with exact 0 and
// 255, constant alpha, constant colour, constant blocks, anti-correlated channels,
// premultiplied ramps, transparent runs, gray blocks wide and narrow (the gray fit). Width 4 * 37 + 2: groups of four, a remainder
// and a partial block in every row.
RgbaVolume block_zoo() {
    RgbaVolume v;
    v.dims = {4 * 37 + 2, 4 * 23 + 1, 3};
    v.rgba.assign(4 * v.voxel_count(), 0);
    std::mt19937 rng(11);
    auto u = [&](int n) { return int(rng() % unsigned(n)); };
    for (uint32_t z = 0; z < v.dims[2]; ++z) {
        for (uint32_t by = 0; 4 * by < v.dims[1]; ++by) {
            for (uint32_t bx = 0; 4 * bx < v.dims[0]; ++bx) {
                const int kind = u(13);
                int base[4], spread = 1 + u(kind == 1 || kind == 12 ? 9 : kind == 9 ? 33 : 256);
                for (int& b : base) b = u(256);
                for (uint32_t i = 0; i < 16; ++i) {
                    const uint32_t x = 4 * bx + i % 4, y = 4 * by + i / 4;
                    if (x >= v.dims[0] || y >= v.dims[1]) continue;
                    int t[4];
                    for (int c = 0; c < 4; ++c) t[c] = std::clamp(base[c] + u(spread) - spread / 2, 0, 255);
                    switch (kind) {
                    case 0: for (int& c : t) c = u(256); break;
                    case 2: if (i % 3 == 0) t[3] = 0; break;
                    case 3: if (i % 4 == 1) t[3] = 255; else if (i % 5 == 0) t[3] = 0; break;
                    case 4: t[3] = base[3]; break;
                    case 5: for (int c = 0; c < 3; ++c) t[c] = base[c]; break;
                    case 6: for (int c = 0; c < 4; ++c) t[c] = base[c]; break;
                    case 7: t[1] = 255 - t[0], t[2] = t[0] / 2; break;
                    case 8: t[3] = int(16 * i); for (int c = 0; c < 3; ++c) t[c] = t[3] * base[c] / 255; break;
                    case 10: for (int& c : t) c = 0; break;
                    case 11: case 12: t[1] = t[2] = t[0]; break;
                    default: break;
                    }
                    uint8_t* p = &v.rgba[4 * ((std::size_t(z) * v.dims[1] + y) * v.dims[0] + x)];
                    for (int c = 0; c < 4; ++c) p[c] = uint8_t(t[c]);
                }
            }
        }
    }
    return v;
}

TEST(Bc3Scalar, SseMatchesScalarOnEveryKindOfBlock) {
    expect_same_as_scalar(block_zoo(), "block zoo");
}

TEST(Bc3Scalar, SseMatchesScalarOnTheClassifiedMriBrain) {
    VOLTEX_REQUIRE_FILE(test::mri_brain());
    WorkerPool pool(2);
    Volume brain = read_volume(test::mri_brain(), ReadOptions{});
    // A slab through the middle: brain, skull edge and background, odd width for edge blocks.
    Volume slab = crop(brain, {0, 0, brain.dims[2] / 2 - 6}, {brain.dims[0], brain.dims[1], 12});
    expect_same_as_scalar(classify(slab, load_transfer_function("mri-brain"), pool), "MRI brain");
}

}  // namespace
}  // namespace voltex

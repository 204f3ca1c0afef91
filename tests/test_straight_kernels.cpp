// The SSE2 row kernels of bc3's straight colour give the integers of their portable twins
// (classify/straight_colour_kernels.h), which builds without SSE2 run instead; and the SSE2
// mean, a float quotient, is the exact rounded integer quotient at both ends of every
// quotient of every weight it can meet.
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "classify/straight_colour_kernels.h"

namespace voltex {
namespace {

#if defined(__SSE2__)

std::vector<uint8_t> random_texels(std::mt19937& rng, uint32_t count, int kind) {
    std::vector<uint8_t> t(4 * std::size_t(count));
    for (auto& b : t) b = uint8_t(rng());
    for (uint32_t i = 0; i < count; ++i) {
        if (kind == 1) t[4 * i + 3] = 255;                      // opaque: the largest products
        if (kind == 2 && rng() % 2) t[4 * i + 3] = 0;           // half transparent
        if (kind == 3) t[4 * i] = t[4 * i + 1] = t[4 * i + 2] = t[4 * i + 3] = 255;  // every byte full
    }
    return t;
}

TEST(StraightKernels, WeightedRowSse2IsThePortableRow) {
    std::mt19937 rng(11);
    // Every length up to three SSE2 steps and a tail, added onto sums that are not zero (the
    // nine rows of a texel go into the same sums).
    for (int kind = 0; kind < 4; ++kind)
        for (uint32_t count = 0; count <= 19; ++count) {
            const std::vector<uint8_t> texels = random_texels(rng, count, kind);
            std::vector<uint32_t> simd(4 * std::size_t(count) + 4), portable;
            for (auto& s : simd) s = uint32_t(rng() % 600000);
            portable = simd;
            straight::add_weighted_row_sse2(texels.data(), count, simd.data());
            straight::add_weighted_row_portable(texels.data(), count, portable.data());
            EXPECT_EQ(simd, portable) << "kind " << kind << ", " << count << " texels";
            // The guard past the row is untouched.
            EXPECT_EQ(simd.back(), portable.back());
        }
}

TEST(StraightKernels, MeanSse2IsThePortableMeanOnRealisticSums) {
    // Column sums made the way classification makes them: nine neighbour rows of texels.
    std::mt19937 rng(12);
    for (int kind = 0; kind < 4; ++kind)
        for (int trial = 0; trial < 2000; ++trial) {
            uint32_t columns[12] = {};
            for (int row = 0; row < 9; ++row) {
                const std::vector<uint8_t> t = random_texels(rng, 3, kind);
                straight::add_weighted_row_portable(t.data(), 3, columns);
            }
            const std::vector<uint8_t> self = random_texels(rng, 1, kind);
            uint8_t a[4], b[4];
            const uint32_t wa = straight::straight_texel_sse2(columns, self.data(), a);
            const uint32_t wb = straight::straight_texel_portable(columns, self.data(), b);
            ASSERT_EQ(wa, wb);
            for (int c = 0; c < 4; ++c) ASSERT_EQ(a[c], b[c]) << "kind " << kind << ", channel " << c;
        }
}

TEST(StraightKernels, FloatQuotientIsExactForEveryWeight) {
    // The weight of a texel is at most 26 neighbours' opacity plus its own kSelfWeight times:
    // 74 x 255. A colour sum is at most 255 times the weight. The rounded mean changes where
    // sum + weight / 2 crosses a multiple of the weight: check the sum on each side of each of
    // those for every weight (all in the first column, the texel itself transparent).
    const uint32_t max_weight = (26 + straight::kSelfWeight) * 255;
    const uint8_t self[4] = {0, 0, 0, 0};
    uint64_t checked = 0;
    for (uint32_t w = 1; w <= max_weight; ++w)
        for (uint32_t q = 0; q <= 255; ++q)
            for (int side = 0; side < 2; ++side) {
                // (sum + w / 2) / w == q at sum = q w - w / 2, and q - 1 one below.
                const int64_t sum = int64_t(q) * w - w / 2 - side;
                if (sum < 0 || sum > int64_t(255) * w) continue;
                const uint32_t columns[12] = {uint32_t(sum), uint32_t(sum), uint32_t(sum), w, 0, 0, 0, 0, 0, 0, 0, 0};
                uint8_t out[4];
                straight::straight_texel_sse2(columns, self, out);
                const uint32_t expected = uint32_t((uint64_t(sum) + w / 2) / w);
                if (out[0] != expected || out[1] != expected || out[2] != expected)
                    FAIL() << "weight " << w << ", sum " << sum << ": " << int(out[0]) << " instead of " << expected;
                ++checked;
            }
    EXPECT_GT(checked, uint64_t(max_weight) * 400);  // both sides of nearly every quotient
}

#else

TEST(StraightKernels, PortableOnlyBuild) { GTEST_SKIP() << "no SSE2 in this build: the portable kernels run"; }

#endif

TEST(StraightKernels, PortableMeanIsTheRoundedWeightedMean) {
    // The texel's own colour counts kSelfWeight times; its opacity is in its own column's
    // sum once already, so the kernel adds it kSelfWeight - 1 more times. Here: a texel of
    // opacity 1 whose column sums hold one neighbour's share, colour 10 at opacity 2.
    uint32_t columns[12] = {};
    columns[4] = 10 * 2 + 11, columns[4 + 1] = 0, columns[4 + 2] = 255, columns[4 + 3] = 2 + 1;
    const uint8_t self[4] = {11, 0, 255, 1};
    uint8_t out[4];
    const uint32_t w = 3 + (straight::kSelfWeight - 1);  // 50
    EXPECT_EQ(straight::straight_texel_portable(columns, self, out), w);
    EXPECT_EQ(out[0], (10 * 2 + 11 * straight::kSelfWeight + w / 2) / w);  // 10.96 -> 11
    EXPECT_EQ(out[1], 0);
    EXPECT_EQ(out[2], (255 * straight::kSelfWeight + w / 2) / w);  // 244.8 -> 245
    EXPECT_EQ(out[3], 1);
    // Half a level rounds up: one neighbour of colour 1 and one of 0, both opacity 1, around
    // a transparent texel.
    const uint32_t half[12] = {1, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 0};
    const uint8_t clear[4] = {200, 200, 200, 0};
    EXPECT_EQ(straight::straight_texel_portable(half, clear, out), 2u);
    EXPECT_EQ(out[0], 1);
    // Transparent with nothing near: weight 0, colour 0.
    const uint32_t zero[12] = {};
    EXPECT_EQ(straight::straight_texel_portable(zero, clear, out), 0u);
    EXPECT_EQ(out[0] | out[1] | out[2] | out[3], 0);
}

}  // namespace
}  // namespace voltex

#include <gtest/gtest.h>

#include "classify/classify.h"
#include "classify/transfer_function.h"
#include "util/worker_pool.h"
#include "util/error.h"

using namespace voltex;

TEST(TransferFunction, ParsesAndInterpolates) {
    auto tf = parse_transfer_function(R"({"space": "data",
        "color": [[0, 0, 0, 0], [100, 1, 0.5, 0]], "opacity": [[0, 0], [50, 0.2], [100, 1]]})", "t.json");
    EXPECT_EQ(tf.space, TransferFunction::Space::Data);
    Rgba c = evaluate(tf, 25);
    EXPECT_NEAR(c.r, 0.25, 1e-6);
    EXPECT_NEAR(c.g, 0.125, 1e-6);
    EXPECT_NEAR(c.a, 0.1, 1e-6);
    EXPECT_NEAR(evaluate(tf, 75).a, 0.6, 1e-6);
    // Outside the points the end values hold.
    EXPECT_NEAR(evaluate(tf, -10).a, 0.0, 1e-6);
    EXPECT_NEAR(evaluate(tf, 1e6).r, 1.0, 1e-6);
}

TEST(TransferFunction, StepBetweenAdjacentValues) {
    auto tf = parse_transfer_function(R"({"color": [[0, 1, 1, 1]],
        "opacity": [[0, 0], [0.5, 0], [0.5, 1], [1, 1]]})", "step.json");
    EXPECT_EQ(evaluate(tf, 0.4999f).a, 0.0f);
    EXPECT_EQ(evaluate(tf, 0.5001f).a, 1.0f);
}

TEST(TransferFunction, RejectsMalformedInput) {
    auto expect_error = [](const std::string& text, const std::string& word) {
        try {
            parse_transfer_function(text, "bad.json");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const Error& e) {
            std::string m = e.what();
            EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
            EXPECT_NE(m.find(word), std::string::npos) << m;
        }
    };
    expect_error("{", "JSON");
    expect_error(R"({"opacity": [[0, 1]]})", "color");
    expect_error(R"({"color": [[0, 1, 1, 1]], "opacity": []})", "opacity");
    expect_error(R"({"color": [[0, 1, 1]], "opacity": [[0, 1]]})", "array of 4");
    expect_error(R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 1.5]]})", "[0, 1]");
    expect_error(R"({"color": [[1, 1, 1, 1], [0, 1, 1, 1]], "opacity": [[0, 1]]})", "sorted");
    expect_error(R"({"space": "hounsfield", "color": [[0, 1, 1, 1]], "opacity": [[0, 1]]})", "space");
    EXPECT_THROW(load_transfer_function("no-such-preset"), Error);
}

TEST(TransferFunction, PresetsLoad) {
    for (const auto& name : preset_names()) {
        TransferFunction tf = load_transfer_function(name);
        EXPECT_FALSE(tf.color.empty()) << name;
        EXPECT_FALSE(tf.opacity.empty()) << name;
    }
}

TEST(Classify, PremultipliedAndIdenticalForEveryThreadCount) {
    std::vector<float> values(37 * 21 * 9);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = float(int(i * 7919 % 3000) - 1000);
    Volume v = volume_of({37, 21, 9}, VoxelType::I16, values);
    TransferFunction tf = load_transfer_function("ct-bone");
    WorkerPool one(1), three(3);
    // As stored, and through a rescale (a transform beside the i16 samples, not a float copy).
    for (Rescale rescale : {Rescale{1, 0}, Rescale{0.75, 212.5}}) {
        v.rescale = rescale;
        RgbaVolume a = classify(v, tf, one), b = classify(v, tf, three);
        ASSERT_EQ(a.rgba, b.rgba);
        for (std::size_t i = 0; i < v.voxel_count(); ++i) {
            const uint8_t* t = &a.rgba[4 * i];
            ASSERT_LE(t[0], t[3]);
            ASSERT_LE(t[1], t[3]);
            ASSERT_LE(t[2], t[3]);
            // The lookup table gives exactly what a direct evaluation of the value gives.
            auto direct = classify_value(tf, float(rescale.apply(values[i])), value_range(v));
            ASSERT_EQ(t[3], direct[3]) << rescale.slope;
            ASSERT_EQ(t[0], direct[0]) << rescale.slope;
        }
    }
}

// classify_straight's colour, summed the slow way: each voxel the opacity-weighted mean colour
// of its 3x3x3 neighbourhood (neighbours outside the volume count nothing), its own colour
// weighted 48 times a neighbour's; opacity its own. Voxels with nothing visible near are the
// unseen-colour fill's: zero in a 4x4 tile with nothing seen, else the tile's mean seen colour.
TEST(Classify, StraightColourIsTheWeightedNeighbourhoodMean) {
    const std::array<uint32_t, 3> dims{23, 18, 7};  // not whole tiles: edge columns and rows
    std::vector<float> values(std::size_t{dims[0]} * dims[1] * dims[2]);
    // Bone-like values in blobs within air, so that every case occurs: seen, unseen beside
    // seen, and whole tiles unseen.
    for (uint32_t z = 0; z < dims[2]; ++z)
        for (uint32_t y = 0; y < dims[1]; ++y)
            for (uint32_t x = 0; x < dims[0]; ++x) {
                const std::size_t i = (std::size_t(z) * dims[1] + y) * dims[0] + x;
                const bool blob = (x / 5 + y / 6 + z / 3) % 3 == 0;
                values[i] = blob ? float(150 + int(i * 7919 % 1500)) : float(-1000 + int(i % 50));
            }
    Volume v = volume_of(dims, VoxelType::I16, values);
    TransferFunction tf = load_transfer_function("ct-bone");
    WorkerPool one(1), three(3);
    const RgbaVolume s = classify_straight(v, tf, three);
    ASSERT_EQ(s.rgba, classify_straight(v, tf, one).rgba);
    ASSERT_EQ(tf.space, TransferFunction::Space::Data);  // the TF takes the values as they are
    auto exact = [&](int x, int y, int z) {
        const Rgba c = evaluate(tf, values[(std::size_t(z) * dims[1] + y) * dims[0] + x]);
        auto byte = [](float f) { return uint32_t(std::lround(std::clamp(f, 0.f, 1.f) * 255.f)); };
        return std::array<uint32_t, 4>{byte(c.r), byte(c.g), byte(c.b), byte(c.a)};
    };
    std::size_t seen = 0, unseen = 0;
    for (int z = 0; z < int(dims[2]); ++z)
        for (int y = 0; y < int(dims[1]); ++y)
            for (int x = 0; x < int(dims[0]); ++x) {
                uint64_t sum[3] = {0, 0, 0}, weight = 0;
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int nx = x + dx, ny = y + dy, nz = z + dz;
                            if (nx < 0 || ny < 0 || nz < 0 || nx >= int(dims[0]) || ny >= int(dims[1]) || nz >= int(dims[2]))
                                continue;
                            const auto n = exact(nx, ny, nz);
                            const uint64_t wgt = n[3] * ((dx | dy | dz) ? 1u : 48u);
                            for (int c = 0; c < 3; ++c) sum[c] += n[c] * wgt;
                            weight += wgt;
                        }
                const uint8_t* t = s.texel(uint32_t(x), uint32_t(y), uint32_t(z));
                ASSERT_EQ(t[3], exact(x, y, z)[3]) << x << "," << y << "," << z;
                if (weight == 0) {
                    ++unseen;
                    continue;
                }
                ++seen;
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(t[c], (sum[c] + weight / 2) / weight) << x << "," << y << "," << z << " channel " << c;
            }
    EXPECT_GT(seen, 200u);
    EXPECT_GT(unseen, 200u);
}

TEST(Classify, NormalizedSpaceUsesTheValueRange) {
    Volume v;
    v.dims = {3, 1, 1};
    v.samples = std::vector<float>{100.f, 150.f, 200.f};
    auto tf = parse_transfer_function(R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 0], [1, 1]]})", "n.json");
    WorkerPool pool(1);
    RgbaVolume r = classify(v, tf, pool);
    EXPECT_EQ(r.rgba[3], 0);
    EXPECT_EQ(r.rgba[7], 128);  // 0.5 * 255 rounded
    EXPECT_EQ(r.rgba[11], 255);
}

TEST(WorkerPool, CoversEveryIndexOnceAndCancels) {
    WorkerPool pool(4);
    std::vector<int> hits(10007, 0);
    ASSERT_TRUE(pool.parallel_for(hits.size(), 64, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i]++;
    }));
    for (int h : hits) ASSERT_EQ(h, 1);
    CancelToken cancel;
    cancel.cancel();
    EXPECT_FALSE(pool.parallel_for(100, 1, [](std::size_t, std::size_t) {}, &cancel));
    EXPECT_THROW(pool.parallel_for(10, 1, [](std::size_t b, std::size_t) {
        if (b == 5) throw Error("boom");
    }), Error);
}

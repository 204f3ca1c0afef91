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

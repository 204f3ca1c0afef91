// Image regression as users get it: the metrics and verdict behind `voltex compare`, the
// marked diff image, and the compare and render --golden commands' exit status and output.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.h"
#include "util/image_compare.h"
#include "util/image_verdict.h"
#include "util/png_io.h"

using namespace voltex;
using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

// A gradient: every pixel different from its neighbours, nothing near the diff marker.
Rgba8Image gradient(uint32_t w, uint32_t h) {
    Rgba8Image img{w, h, std::vector<uint8_t>(std::size_t(w) * h * 4, 255)};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            uint8_t* p = &img.rgba[(std::size_t(y) * w + x) * 4];
            p[0] = uint8_t(30 + 150 * x / w);
            p[1] = uint8_t(30 + 150 * y / h);
            p[2] = uint8_t(100);
        }
    return img;
}

uint8_t* pixel(Rgba8Image& img, uint32_t x, uint32_t y) { return &img.rgba[(std::size_t(y) * img.width + x) * 4]; }
bool is_colour(const Rgba8Image& img, std::size_t p, const std::array<uint8_t, 3>& c) {
    return img.rgba[4 * p] == c[0] && img.rgba[4 * p + 1] == c[1] && img.rgba[4 * p + 2] == c[2];
}
bool is_marker(const Rgba8Image& img, std::size_t p) { return is_colour(img, p, kDiffMarker); }

CommandRun run_cli(const std::string& args) { return run_command(std::string(VOLTEX_CLI) + " " + args); }

}  // namespace

// ---- metrics -----------------------------------------------------------------------------

TEST(ImageMetrics, PerChannelMaximumAndBias) {
    Rgba8Image expected = gradient(16, 8), actual = expected;
    for (std::size_t p = 0; p < 16 * 8; ++p) {
        actual.rgba[4 * p] = uint8_t(actual.rgba[4 * p] + 3);          // R: +3 everywhere
        if (p % 2) actual.rgba[4 * p + 1] = uint8_t(actual.rgba[4 * p + 1] - 8);  // G: -8 on half
    }
    ImageDiff d = compare_images(actual, expected, 5);
    EXPECT_EQ(d.width, 16u);
    EXPECT_EQ(d.height, 8u);
    EXPECT_DOUBLE_EQ(d.max_abs_channel[0], 3);
    EXPECT_DOUBLE_EQ(d.max_abs_channel[1], 8);
    EXPECT_DOUBLE_EQ(d.max_abs_channel[2], 0);
    EXPECT_DOUBLE_EQ(d.max_abs, 8);
    EXPECT_DOUBLE_EQ(d.mean_signed[0], 3);
    EXPECT_DOUBLE_EQ(d.mean_signed[1], -4);
    EXPECT_DOUBLE_EQ(d.mean_signed[2], 0);
    EXPECT_EQ(d.pixels_over_tolerance, 64u);  // the G pixels; R's 3 is within 5
    EXPECT_DOUBLE_EQ(d.fraction_over_tolerance(), 0.5);
}

// ---- the verdict ---------------------------------------------------------------------------

TEST(ImageVerdict, IdenticalPassesWithDefaults) {
    Rgba8Image a = gradient(20, 10);
    ImageVerdict v = judge_images(a, a, {});
    EXPECT_TRUE(v.pass);
    EXPECT_EQ(v.summary, "identical (20x10)");
}

TEST(ImageVerdict, OnePixelOverMaxDiffFailsUnlessAFractionAllowsIt) {
    Rgba8Image expected = gradient(100, 100), actual = expected;
    pixel(actual, 3, 4)[1] = uint8_t(pixel(actual, 3, 4)[1] + 50);
    ImageTolerance t;
    t.max_diff = 2;
    ImageVerdict v = judge_images(expected, actual, t);
    EXPECT_FALSE(v.pass);
    EXPECT_EQ(v.diff.pixels_over_tolerance, 1u);
    EXPECT_EQ(v.summary.rfind("1 pixel(s) (0.0100%) over max-diff 2, max 50, PSNR ", 0), 0u) << v.summary;
    t.max_fraction = 1e-4;  // exactly one pixel of 10000
    EXPECT_TRUE(judge_images(expected, actual, t).pass);
    t.max_fraction = 0.99e-4;
    EXPECT_FALSE(judge_images(expected, actual, t).pass);
    t.max_diff = 50;  // "over" is strictly greater
    t.max_fraction = 0;
    EXPECT_TRUE(judge_images(expected, actual, t).pass);
}

TEST(ImageVerdict, PsnrToleranceIsJudgedWhenGiven) {
    Rgba8Image expected = gradient(32, 32), actual = expected;
    for (std::size_t i = 0; i < actual.rgba.size(); i += 4) actual.rgba[i] = uint8_t(actual.rgba[i] + 4);
    ImageTolerance t;
    t.max_diff = 4;
    ImageVerdict v = judge_images(expected, actual, t);
    EXPECT_TRUE(v.pass) << v.summary;  // PSNR is 40.9 dB but not judged
    t.min_psnr = 45;
    v = judge_images(expected, actual, t);
    EXPECT_FALSE(v.pass);
    EXPECT_NE(v.summary.find("PSNR 40.9 dB (tolerance psnr >= 45)"), std::string::npos) << v.summary;
    t.min_psnr = 40;
    EXPECT_TRUE(judge_images(expected, actual, t).pass);
}

TEST(ImageVerdict, SizeMismatchFailsNamingBothSizes) {
    ImageVerdict v = judge_images(gradient(64, 48), gradient(32, 48), {});
    EXPECT_FALSE(v.pass);
    EXPECT_FALSE(v.same_size);
    EXPECT_EQ(v.summary, "sizes differ: expected 64x48, actual 32x48");
}

TEST(ImageVerdict, ToleranceRangesAreChecked) {
    ImageTolerance t;
    t.max_diff = 256;
    expect_error([&] { check_tolerance(t, "--", '-'); }, {"--max-diff", "0 to 255"});
    t = {};
    t.max_fraction = 5;  // someone meaning 5%
    expect_error([&] { check_tolerance(t, "--", '-'); }, {"--max-fraction", "not a percentage"});
    t = {};
    t.min_psnr = -1;
    expect_error([&] { check_tolerance(t, "suite.json: defaults.", '_'); }, {"suite.json: defaults.psnr"});
}

// ---- the marked diff image -----------------------------------------------------------------

// The changed pixel in the marker colour, a square outline 4 pixels out around it, and
// everything else the dimmed expected image.
TEST(MarkedDiff, OneChangedPixelIsMarkedAndOutlined) {
    Rgba8Image expected = gradient(40, 30), actual = expected;
    pixel(actual, 17, 11)[2] = uint8_t(pixel(actual, 17, 11)[2] - 30);
    Rgba8Image d = marked_diff_image(expected, actual, 2);
    for (uint32_t y = 0; y < 30; ++y)
        for (uint32_t x = 0; x < 40; ++x) {
            const std::size_t p = std::size_t(y) * 40 + x;
            const int distance = std::max(std::abs(int(x) - 17), std::abs(int(y) - 11));
            EXPECT_EQ(is_marker(d, p), distance == 0) << x << "," << y;
            EXPECT_EQ(is_colour(d, p, kDiffOutline), distance == kDiffOutlineDistance) << x << "," << y;
            if (distance != 0 && distance != kDiffOutlineDistance) {
                EXPECT_EQ(int(d.rgba[4 * p]), expected.rgba[4 * p] / 4) << x << "," << y;
            }
        }
}

// Regions get one outline around them, none inside; at the border it is clipped.
TEST(MarkedDiff, OutlineSurroundsARegionAndIsClippedAtTheBorder) {
    Rgba8Image expected = gradient(30, 20), actual = expected;
    for (uint32_t y = 0; y < 6; ++y)
        for (uint32_t x = 10; x < 20; ++x) pixel(actual, x, y)[0] = uint8_t(pixel(actual, x, y)[0] + 9);
    Rgba8Image d = marked_diff_image(expected, actual, 8);
    for (uint32_t y = 0; y < 20; ++y)
        for (uint32_t x = 0; x < 30; ++x) {
            const std::size_t p = std::size_t(y) * 30 + x;
            const int dx = x < 10 ? 10 - int(x) : x >= 20 ? int(x) - 19 : 0;
            const int dy = y >= 6 ? int(y) - 5 : 0;
            const int distance = std::max(dx, dy);
            EXPECT_EQ(is_marker(d, p), distance == 0) << x << "," << y;
            EXPECT_EQ(is_colour(d, p, kDiffOutline), distance == kDiffOutlineDistance) << x << "," << y;
        }
}

TEST(MarkedDiff, AgreementIsTheDimmedExpectedAndSmallDifferencesAreGrey) {
    Rgba8Image expected = gradient(8, 8), actual = expected;
    pixel(actual, 2, 3)[0] = uint8_t(pixel(actual, 2, 3)[0] + 2);  // within max-diff 2
    Rgba8Image d = marked_diff_image(expected, actual, 2, 10);
    for (std::size_t p = 0; p < 64; ++p) {
        const int grey = p == 3 * 8 + 2 ? 20 : 0;
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(int(d.rgba[4 * p + c]), expected.rgba[4 * p + c] / 4 + grey) << "pixel " << p << " channel " << c;
        EXPECT_EQ(d.rgba[4 * p + 3], 255);
    }
    EXPECT_THROW(marked_diff_image(gradient(8, 8), gradient(8, 9), 0), Error);
}

// The marks are unambiguous even where the expected image has the marker colour itself.
TEST(MarkedDiff, MarkerColourInTheExpectedImageIsNotAMark) {
    Rgba8Image expected{4, 4, std::vector<uint8_t>(64, 255)};
    for (std::size_t p = 0; p < 16; ++p) expected.rgba[4 * p + 1] = 0;  // all magenta
    Rgba8Image actual = expected;
    actual.rgba[4 * 5 + 1] = 1;  // within tolerance 1
    Rgba8Image d = marked_diff_image(expected, actual, 1, 255);
    for (std::size_t p = 0; p < 16; ++p) {
        EXPECT_FALSE(is_marker(d, p)) << "pixel " << p;
        EXPECT_FALSE(is_colour(d, p, kDiffOutline)) << "pixel " << p;
    }
}

// ---- voltex compare ------------------------------------------------------------------------

TEST(CompareCli, IdenticalImagesExitZero) {
    TempDir dir;
    write_png_rgba8(dir.file("a.png"), gradient(64, 64));
    write_png_rgba8(dir.file("b.png"), gradient(64, 64));
    CommandRun r = run_cli("compare " + dir.file("a.png") + " " + dir.file("b.png"));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "voltex compare: PASS " + dir.file("a.png") + " vs " + dir.file("b.png") +
                         ": identical (64x64)\n");
}

TEST(CompareCli, OnePixelBeyondToleranceExitsOneAndTheDiffMarksIt) {
    TempDir dir;
    Rgba8Image expected = gradient(64, 64), actual = expected;
    pixel(actual, 40, 9)[0] = uint8_t(pixel(actual, 40, 9)[0] + 50);
    write_png_rgba8(dir.file("expected.png"), expected);
    write_png_rgba8(dir.file("actual.png"), actual);
    CommandRun r = run_cli("compare " + dir.file("expected.png") + " " + dir.file("actual.png") +
                           " --max-diff 2 --psnr 40 --diff " + dir.file("diff.png"));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_EQ(r.out.rfind("voltex compare: FAIL " + dir.file("expected.png") + " vs " + dir.file("actual.png") +
                              ": 1 pixel(s) (0.0244%) over max-diff 2, max 50, PSNR ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("(tolerance psnr >= 40)"), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    Rgba8Image d = read_png_rgba8(dir.file("diff.png"));
    ASSERT_EQ(d.width, 64u);
    for (std::size_t p = 0; p < 64 * 64; ++p) EXPECT_EQ(is_marker(d, p), p == 9 * 64 + 40) << "pixel " << p;
    // The same pair passes once the tolerance admits the change.
    EXPECT_EQ(run_cli("compare " + dir.file("expected.png") + " " + dir.file("actual.png") + " --max-diff 50").status, 0);
}

TEST(CompareCli, TruncatedPngExitsTwoNamingTheFile) {
    TempDir dir;
    write_png_rgba8(dir.file("good.png"), gradient(64, 64));
    std::ifstream in(dir.file("good.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir.file("truncated.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    CommandRun r = run_cli("compare " + dir.file("good.png") + " " + dir.file("truncated.png"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(r.out.rfind("voltex: " + dir.file("truncated.png") + ": ", 0), 0u) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    r = run_cli("compare " + dir.file("missing.png") + " " + dir.file("good.png"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(dir.file("missing.png")), std::string::npos) << r.out;
}

TEST(CompareCli, SizeMismatchExitsOneWithTheSizes) {
    TempDir dir;
    write_png_rgba8(dir.file("a.png"), gradient(64, 64));
    write_png_rgba8(dir.file("b.png"), gradient(64, 32));
    CommandRun r = run_cli("compare " + dir.file("a.png") + " " + dir.file("b.png") + " --diff " + dir.file("d.png"));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("sizes differ: expected 64x64, actual 64x32"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir.file("d.png")));
}

TEST(CompareCli, JsonHasEveryMetric) {
    TempDir dir;
    Rgba8Image expected = gradient(50, 20), actual = expected;
    pixel(actual, 1, 1)[2] = uint8_t(pixel(actual, 1, 1)[2] + 10);
    write_png_rgba8(dir.file("e.png"), expected);
    write_png_rgba8(dir.file("a.png"), actual);
    CommandRun r = run_cli("compare " + dir.file("e.png") + " " + dir.file("a.png") + " --json --max-diff 3 --max-fraction 0.01");
    EXPECT_EQ(r.status, 0) << r.out;
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["verdict"], "pass");
    EXPECT_EQ(j["width"], 50);
    EXPECT_EQ(j["height"], 20);
    EXPECT_EQ(j["max_abs"]["b"], 10.0);
    EXPECT_EQ(j["max_abs"]["r"], 0.0);
    EXPECT_EQ(j["max_abs"]["overall"], 10.0);
    EXPECT_DOUBLE_EQ(j["mean_signed_diff"]["b"].get<double>(), 10.0 / 1000);
    EXPECT_EQ(j["pixels_over_max_diff"], 1);
    EXPECT_DOUBLE_EQ(j["fraction_over_max_diff"].get<double>(), 0.001);
    for (const char* key : {"psnr", "rmse", "ssim", "summary", "expected", "actual", "diff_image"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["tolerance"]["max_diff"], 3.0);
    EXPECT_EQ(j["tolerance"]["max_fraction"], 0.01);
    EXPECT_TRUE(j["tolerance"]["psnr"].is_null());
    // An error is JSON too, so a script reading stdout always gets an object.
    r = run_command("(" + std::string(VOLTEX_CLI) + " compare " + dir.file("e.png") + " " + dir.file("nope.png") +
                    " --json 2>/dev/null)");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(nlohmann::json::parse(r.out)["verdict"], "error");
}

TEST(CompareCli, BadUseExitsTwo) {
    EXPECT_EQ(run_cli("compare only-one.png").status, 2);
    CommandRun r = run_cli("compare a.png b.png --max-diff 300");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("--max-diff"), std::string::npos) << r.out;
    EXPECT_EQ(run_cli("compare a.png b.png --frobnicate").status, 2);
}

// ---- voltex render --golden ------------------------------------------------------------------

TEST(RenderGolden, UpdateThenPassThenFailOnAnAlteredGolden) {
    TempDir dir;
    const std::string size = "--width 48 --height 40 --validation ";
    const std::string golden = dir.file("g.png");
    CommandRun r = run_cli("render " + size + "--golden " + golden);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(golden + ": golden image not found"), std::string::npos) << r.out;

    // Run in the temp folder, to see that --golden without -o leaves no voltex.png behind.
    r = run_command("cd " + dir.str() + " && " + VOLTEX_CLI + " render " + size + "--golden g.png --update-golden --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out, "voltex render: golden image g.png written (48x40)\n");
    EXPECT_FALSE(fs::exists(dir.file("voltex.png")));

    r = run_cli("render " + size + "--golden " + golden + " --quiet");
    EXPECT_EQ(r.status, 0) << r.out;  // renders are deterministic: identical
    EXPECT_TRUE(r.out.empty()) << r.out;

    Rgba8Image altered = read_png_rgba8(golden);
    for (uint32_t y = 10; y < 14; ++y)
        for (uint32_t x = 20; x < 24; ++x) pixel(altered, x, y)[0] = uint8_t(pixel(altered, x, y)[0] ^ 0x80);
    write_png_rgba8(golden, altered);
    r = run_cli("render " + size + "--golden " + golden + " --max-diff 12 --diff " + dir.file("diff.png"));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("voltex render: FAIL " + golden + " vs rendered image: 16 pixel(s)"), std::string::npos)
        << r.out;
    Rgba8Image d = read_png_rgba8(dir.file("diff.png"));
    EXPECT_TRUE(is_marker(d, 12 * 48 + 21));

    EXPECT_EQ(run_cli("render " + size + "--max-diff 3").status, 1);  // no --golden: main's usage error
    EXPECT_EQ(run_cli("render " + size + "--golden " + golden + " --update-golden --volume " + dir.file("x.nrrd")).status, 2);
}

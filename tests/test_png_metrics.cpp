// PNG I/O and image metrics. These need no GPU.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
struct TempDir {
    fs::path path;
    TempDir() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("voltex-png-test-" + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ignored;
        fs::remove_all(path, ignored);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename());
        return out;
    }
};

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Rgba8Image pattern_image(uint32_t w, uint32_t h, unsigned seed) {
    std::mt19937 rng(seed);
    Rgba8Image img{w, h, std::vector<uint8_t>(std::size_t(w) * h * 4)};
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            uint8_t* p = &img.rgba[(std::size_t(y) * w + x) * 4];
            // A smooth gradient plus a little noise: structure for SSIM, variety for PNG.
            p[0] = uint8_t(20 + (x * 180) / w + rng() % 8);
            p[1] = uint8_t(20 + (y * 180) / h + rng() % 8);
            p[2] = uint8_t(20 + ((x + y) * 90) / (w + h) + rng() % 8);
            p[3] = uint8_t(rng() % 256);
        }
    }
    return img;
}

template <typename F>
std::string error_message(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no voltex::Error thrown)";
}

// ---- PNG ---------------------------------------------------------------------------------

TEST(PngIo, RoundTripIsExact) {
    TempDir dir;
    Rgba8Image img = pattern_image(37, 23, 1);
    write_png_rgba8(dir.file("a.png"), img);
    Rgba8Image back = read_png_rgba8(dir.file("a.png"));
    EXPECT_EQ(back.width, 37u);
    EXPECT_EQ(back.height, 23u);
    EXPECT_EQ(back.rgba, img.rgba);
}

TEST(PngIo, ReadsGreyAndRgbFilesAsRgba) {
    // Written with libpng's simplified API, i.e. not by the code under test.
    TempDir dir;
    auto write_with = [&](const std::string& name, uint32_t format, std::vector<uint8_t> px) {
        png_image image{};
        image.version = PNG_IMAGE_VERSION;
        image.width = 2;
        image.height = 1;
        image.format = format;
        ASSERT_TRUE(
            png_image_write_to_file(&image, dir.file(name).c_str(), 0, px.data(), 0, nullptr));
    };
    write_with("grey.png", PNG_FORMAT_GRAY, {7, 200});
    write_with("rgb.png", PNG_FORMAT_RGB, {1, 2, 3, 250, 251, 252});

    Rgba8Image grey = read_png_rgba8(dir.file("grey.png"));
    EXPECT_EQ(grey.rgba, (std::vector<uint8_t>{7, 7, 7, 255, 200, 200, 200, 255}));
    Rgba8Image rgb = read_png_rgba8(dir.file("rgb.png"));
    EXPECT_EQ(rgb.rgba, (std::vector<uint8_t>{1, 2, 3, 255, 250, 251, 252, 255}));
}

TEST(PngIo, WriteLeavesOnlyTheTargetFile) {
    TempDir dir;
    write_png_rgba8(dir.file("out.png"), pattern_image(8, 8, 2));
    write_png_rgba8(dir.file("out.png"), pattern_image(9, 9, 3));  // replaces it
    EXPECT_EQ(dir.names(), std::vector<std::string>{"out.png"});
    EXPECT_EQ(read_png_rgba8(dir.file("out.png")).width, 9u);
}

TEST(PngIo, WriteIntoMissingFolderThrows) {
    TempDir dir;
    std::string path = dir.file("no-such-folder/out.png");
    std::string msg = error_message([&] { write_png_rgba8(path, pattern_image(4, 4, 4)); });
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
}

TEST(PngIo, FailedEncodeLeavesExistingFileUntouched) {
    TempDir dir;
    std::string path = dir.file("keep.png");
    write_png_rgba8(path, pattern_image(5, 5, 5));
    std::string before = read_bytes(path);
    // libpng rejects a zero width in the middle of encoding (its longjmp error path).
    uint8_t pixel[4] = {1, 2, 3, 4};
    std::string msg = error_message([&] { write_png_rgba8(path, 0, 1, pixel); });
    EXPECT_NE(msg.find(path + ": "), std::string::npos) << msg;
    EXPECT_NE(msg.find("width"), std::string::npos) << msg;
    EXPECT_EQ(read_bytes(path), before);
    EXPECT_EQ(dir.names(), std::vector<std::string>{"keep.png"});
}

TEST(PngIo, FailedRenameRemovesTheTempFile) {
    // A directory in the way makes the final rename fail after the temp file was written
    // (this works as root, unlike permission tricks).
    TempDir dir;
    fs::create_directory(dir.path / "taken.png");
    fs::create_directory(dir.path / "taken.png" / "child");
    std::string msg =
        error_message([&] { write_png_rgba8(dir.file("taken.png"), pattern_image(4, 4, 6)); });
    EXPECT_NE(msg.find("taken.png: "), std::string::npos) << msg;
    EXPECT_EQ(dir.names(), std::vector<std::string>{"taken.png"});
    EXPECT_TRUE(fs::is_directory(dir.path / "taken.png" / "child"));
}

TEST(PngIo, ReadErrorsNameTheFile) {
    TempDir dir;
    std::string missing = dir.file("missing.png");
    EXPECT_NE(error_message([&] { read_png_rgba8(missing); }).find(missing + ": cannot open"),
              std::string::npos);

    std::string text = dir.file("text.png");
    std::ofstream(text) << "this is not an image";
    EXPECT_EQ(error_message([&] { read_png_rgba8(text); }), text + ": not a PNG file");

    std::string good = dir.file("good.png"), cut = dir.file("cut.png");
    write_png_rgba8(good, pattern_image(64, 64, 7));
    std::string bytes = read_bytes(good);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_EQ(error_message([&] { read_png_rgba8(cut); }).rfind(cut + ": corrupt PNG", 0), 0u);

    std::string flipped = dir.file("flipped.png");
    bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x55);  // breaks the data CRC
    std::ofstream(flipped, std::ios::binary) << bytes;
    EXPECT_EQ(error_message([&] { read_png_rgba8(flipped); }).rfind(flipped + ": ", 0), 0u);
}

// ---- metrics -----------------------------------------------------------------------------

TEST(ImageCompare, IdenticalImages) {
    Rgba8Image a = pattern_image(40, 30, 8);
    ImageDiff d = compare_images(a, a);
    EXPECT_EQ(d.rmse, 0.0);
    EXPECT_EQ(d.max_abs, 0.0);
    EXPECT_TRUE(std::isinf(d.psnr) && d.psnr > 0);
    EXPECT_DOUBLE_EQ(d.ssim, 1.0);
    EXPECT_EQ(d.pixels_over_tolerance, 0u);
}

TEST(ImageCompare, ConstantOffsetGivesExactRmseAndPsnr) {
    Rgba8Image a = pattern_image(40, 30, 9);
    Rgba8Image b = a;
    for (std::size_t i = 0; i < b.rgba.size(); ++i) {
        if (i % 4 == 3) {
            b.rgba[i] = uint8_t(255 - b.rgba[i]);  // alpha is ignored
        } else {
            b.rgba[i] = uint8_t(b.rgba[i] + 10);
        }
    }
    ImageDiff d = compare_images(a, b, 9.5);
    EXPECT_DOUBLE_EQ(d.rmse, 10.0);
    EXPECT_DOUBLE_EQ(d.psnr, 20 * std::log10(255.0 / 10.0));
    EXPECT_EQ(d.max_abs, 10.0);
    EXPECT_EQ(d.pixels_over_tolerance, 40u * 30u);
    EXPECT_EQ(compare_images(a, b, 10).pixels_over_tolerance, 0u);
    // A uniform shift keeps all structure: high SSIM, but not perfect.
    EXPECT_LT(d.ssim, 1.0);
    EXPECT_GT(d.ssim, 0.95);
}

TEST(ImageCompare, SsimFallsWithNoise) {
    Rgba8Image a = pattern_image(64, 48, 10);
    auto noisy = [&](int amplitude) {
        std::mt19937 rng(11);
        std::uniform_int_distribution<int> noise(-amplitude, amplitude);
        Rgba8Image b = a;
        for (std::size_t i = 0; i < b.rgba.size(); ++i) {
            b.rgba[i] = uint8_t(std::clamp(int(b.rgba[i]) + noise(rng), 0, 255));
        }
        return compare_images(a, b).ssim;
    };
    double light = noisy(8), heavy = noisy(60);
    EXPECT_LT(light, 1.0);
    EXPECT_LT(heavy, light);
    EXPECT_LT(heavy, 0.5);
    EXPECT_GT(heavy, -1.0);
}

TEST(ImageCompare, FloatImagesMatchEightBitOnes) {
    Rgba8Image a = pattern_image(20, 12, 12), b = pattern_image(20, 12, 13);
    // A tolerance between whole numbers: float rounding must not move a pixel across it.
    ImageDiff d8 = compare_images(a, b, 3.5);
    ImageDiff df = compare_images(rgb_from_rgba8(a), rgb_from_rgba8(b), 20, 12, 3.5);
    EXPECT_NEAR(df.rmse, d8.rmse, 1e-4);
    EXPECT_NEAR(df.psnr, d8.psnr, 1e-4);
    EXPECT_NEAR(df.ssim, d8.ssim, 1e-6);
    EXPECT_NEAR(df.max_abs, d8.max_abs, 1e-3);
    EXPECT_EQ(df.pixels_over_tolerance, d8.pixels_over_tolerance);

    // Back to 8 bits: alpha becomes opaque, colours round-trip exactly.
    Rgba8Image back = rgba8_from_rgb(rgb_from_rgba8(a), 20, 12);
    EXPECT_EQ(compare_images(a, back).max_abs, 0.0);
    EXPECT_EQ(back.rgba[3], 255);
}

TEST(ImageCompare, SizeMismatchThrows) {
    EXPECT_THROW(compare_images(pattern_image(4, 4, 1), pattern_image(4, 5, 1)), Error);
    EXPECT_THROW(compare_images(std::vector<float>(12), std::vector<float>(11), 2, 2), Error);
    EXPECT_THROW(diff_image(pattern_image(4, 4, 1), pattern_image(5, 4, 1)), Error);
}

TEST(ImageCompare, DiffImageAmplifiesAndClamps) {
    Rgba8Image a{1, 2, {100, 100, 100, 0, 50, 60, 70, 0}};
    Rgba8Image b{1, 2, {103, 100, 90, 255, 50, 160, 70, 255}};
    Rgba8Image d = diff_image(a, b, 4);
    EXPECT_EQ(d.rgba, (std::vector<uint8_t>{12, 0, 40, 255, 0, 255, 0, 255}));
}

}  // namespace
}  // namespace voltex

// PNG I/O, image metrics, the bitmap font and the chart renderer. These need no GPU.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "plot/axis_ticks.h"
#include "plot/bitmap_font.h"
#include "plot/canvas.h"
#include "plot/chart.h"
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
        path = fs::temp_directory_path() / ("voltex-plot-test-" + std::to_string(rd()));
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

// ---- font, ticks, canvas -----------------------------------------------------------------

TEST(BitmapFont, EveryPrintableCharacterHasItsOwnGlyph) {
    std::set<std::vector<bool>> seen;
    for (int c = 33; c <= 126; ++c) {
        std::vector<bool> bits;
        for (int row = 0; row < kGlyphRows; ++row) {
            for (int col = 0; col < kGlyphWidth; ++col) {
                bits.push_back(glyph_pixel(char(c), col, row));
            }
        }
        EXPECT_NE(std::count(bits.begin(), bits.end(), true), 0) << "blank glyph for " << char(c);
        EXPECT_TRUE(seen.insert(bits).second) << "glyph for " << char(c) << " duplicates another";
    }
    for (int row = 0; row < kGlyphRows; ++row) {
        for (int col = 0; col < kGlyphWidth; ++col) EXPECT_FALSE(glyph_pixel(' ', col, row));
    }
    EXPECT_TRUE(glyph_pixel('g', 1, 8));     // descender row
    EXPECT_TRUE(glyph_pixel('\x01', 0, 0));  // unknown bytes show as a box
    EXPECT_EQ(text_width("ab", 1), 11);
    EXPECT_EQ(text_width("ab\nabc", 2), 34);
    EXPECT_EQ(text_height("a\nb", 1), kLineHeight + kGlyphRows);
}

TEST(AxisTicks, LinearTicksUseOneTwoFiveSteps) {
    Axis a = make_axis(0, 100, {});
    std::vector<std::string> labels;
    for (const Tick& t : a.ticks) labels.push_back(t.label);
    EXPECT_EQ(labels, (std::vector<std::string>{"0", "20", "40", "60", "80", "100"}));
    EXPECT_LT(a.lo, 0.0);
    EXPECT_GT(a.hi, 100.0);

    Axis bars = make_axis(3, 47, {false, 0.05, true, 6});
    EXPECT_EQ(bars.lo, 0.0);  // bars need their base on the frame
    EXPECT_EQ(bars.ticks.front().label, "0");

    EXPECT_EQ(nice_step(0.9, 3), 0.2);
    EXPECT_EQ(nice_step(70, 2), 50);
    EXPECT_EQ(format_tick(0.25, 0.05), "0.25");
    EXPECT_EQ(format_tick(2e6, 5e5), "2e6");
    EXPECT_EQ(format_tick(2.5e6, 5e5), "2.5e6");
    EXPECT_EQ(format_tick(-3, 1), "-3");
    EXPECT_EQ(format_value(12.0), "12");
    EXPECT_EQ(format_value(3.14159), "3.14");
}

TEST(AxisTicks, LogTicksOnDecades) {
    Axis a = make_axis(1, 1000, {true, 0.05, false, 6});
    std::vector<std::string> labels;
    for (const Tick& t : a.ticks) {
        if (!t.label.empty()) labels.push_back(t.label);
    }
    EXPECT_EQ(labels, (std::vector<std::string>{"1", "10", "100", "1000"}));
    EXPECT_GT(a.ticks.size(), labels.size());  // minor ticks 2..9 in between
    EXPECT_NEAR(a.fraction(std::sqrt(a.lo * a.hi)), 0.5, 1e-12);

    Axis narrow = make_axis(3, 40, {true, 0.05, false, 6});
    labels.clear();
    for (const Tick& t : narrow.ticks) labels.push_back(t.label);
    EXPECT_EQ(labels, (std::vector<std::string>{"5", "10", "20"}));
}

TEST(Canvas, TextStaysInsideItsBox) {
    Canvas c(60, 40);
    c.text(5, 6, "Hg", {0, 0, 0, 255}, 2);
    int w = text_width("Hg", 2), h = text_height("Hg", 2);
    int dark_inside = 0, dark_outside = 0;
    for (int y = 0; y < c.height(); ++y) {
        for (int x = 0; x < c.width(); ++x) {
            bool dark = c.pixel(x, y).r == 0;
            bool inside = x >= 5 && x < 5 + w && y >= 6 && y < 6 + h;
            (inside ? dark_inside : dark_outside) += dark;
        }
    }
    EXPECT_GT(dark_inside, 20);
    EXPECT_EQ(dark_outside, 0);
}

TEST(Canvas, DrawingIsClipped) {
    Canvas c(20, 20);
    c.clip = {5, 5, 10, 10};
    c.fill_rect(0, 0, 20, 20, {255, 0, 0, 255});
    c.line(0, 10.5, 20, 10.5, {0, 0, 255, 255}, 3);
    EXPECT_EQ(c.pixel(4, 4), (Color{255, 255, 255, 255}));
    EXPECT_EQ(c.pixel(5, 5), (Color{255, 0, 0, 255}));
    EXPECT_EQ(c.pixel(10, 10), (Color{0, 0, 255, 255}));
    EXPECT_EQ(c.pixel(2, 10), (Color{255, 255, 255, 255}));
}

// ---- charts ------------------------------------------------------------------------------

bool is_dark(Color p) { return p.r < 80 && p.g < 80 && p.b < 80; }

int dark_pixels_in_rows(const Canvas& c, int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
        for (int x = 0; x < c.width(); ++x) n += is_dark(c.pixel(x, y));
    }
    return n;
}

Canvas read_canvas(const std::string& path) {
    Canvas c(1, 1);
    c.image = read_png_rgba8(path);
    c.clip = {0, 0, c.width(), c.height()};
    return c;
}

Chart flat_line_chart(const std::string& title) {
    // A horizontal line at y = 5 spans the plot's full width through its vertical middle.
    Chart chart;
    chart.title = title;
    chart.x_label = "x axis";
    chart.y_label = "y axis";
    chart.series.push_back({"flat", {0, 5, 10}, {5, 5, 5}, true, true, {"a", "b", "c"}});
    return chart;
}

TEST(Chart, LineChartPng) {
    TempDir dir;
    render_line_chart(flat_line_chart("Title text"), dir.file("line.png"), 640, 480);
    Canvas c = read_canvas(dir.file("line.png"));
    ASSERT_EQ(c.width(), 640);
    ASSERT_EQ(c.height(), 480);
    EXPECT_EQ(c.pixel(0, 0), (Color{255, 255, 255, 255}));
    EXPECT_EQ(c.pixel(639, 479), (Color{255, 255, 255, 255}));

    int series_pixels = 0;
    for (int y = c.height() / 3; y < 2 * c.height() / 3; ++y) {
        series_pixels += c.pixel(c.width() / 2, y) == palette_color(0);
    }
    EXPECT_GE(series_pixels, 1) << "the line should cross the middle of the plot";
    EXPECT_GT(dark_pixels_in_rows(c, 0, 40), 50) << "title text expected at the top";

    // Control: without a title the same band is blank, so the check above means something.
    Canvas untitled = draw_line_chart(flat_line_chart(""), 640, 480);
    EXPECT_EQ(dark_pixels_in_rows(untitled, 0, 12), 0);
}

TEST(Chart, LineChartSkipsUnplottablePoints) {
    Chart chart = flat_line_chart("log axes");
    chart.log_x = chart.log_y = true;
    chart.series.push_back(
        {"with gaps", {-1, 0, 1, 10, NAN, 100}, {1, 2, 3, 0, 5, 60}, true, true, {}});
    chart.highlight_polyline = {{1, 3}, {100, 60}};
    chart.highlight_label = "front";
    Canvas c = draw_line_chart(chart, 500, 300);
    int orange = 0;
    for (std::size_t i = 0; i < c.image.rgba.size(); i += 4) {
        const uint8_t* p = &c.image.rgba[i];
        orange += Color{p[0], p[1], p[2], p[3]} == palette_color(1);
    }
    EXPECT_GT(orange, 20);
    EXPECT_THROW(draw_line_chart(chart, 100, 100), Error);
    chart.series[0].y.pop_back();
    EXPECT_THROW(draw_line_chart(chart, 500, 300), Error);
}

// The rows holding a dashed horizontal line: many dark pixels below the title.
int rows_with_long_dark_runs(const Canvas& c) {
    int rows = 0;
    for (int y = 50; y < c.height(); ++y) rows += dark_pixels_in_rows(c, y, y + 1) > c.width() / 3;
    return rows;
}

TEST(Chart, BarChartPng) {
    BarChart chart;
    chart.title = "Memory";
    chart.y_label = "MiB";
    chart.groups = {"scene one", "scene two"};
    chart.bar_labels = {"RGBA8", "BC3"};
    chart.values = {{10, 5}, {20, 5}};
    chart.reference_line = 15;
    chart.reference_label = "budget";
    TempDir dir;
    render_bar_chart(chart, dir.file("bars.png"), 600, 400);
    Canvas c = read_canvas(dir.file("bars.png"));
    ASSERT_EQ(c.width(), 600);
    ASSERT_EQ(c.height(), 400);
    EXPECT_EQ(c.pixel(0, 0), (Color{255, 255, 255, 255}));
    EXPECT_GT(dark_pixels_in_rows(c, 0, 40), 30);

    // Bar area follows the values: first bars total 30, second 10 (legend swatches are equal).
    int first = 0, second = 0;
    for (int y = 0; y < c.height(); ++y) {
        for (int x = 0; x < c.width(); ++x) {
            first += c.pixel(x, y) == palette_color(0);
            second += c.pixel(x, y) == palette_color(1);
        }
    }
    EXPECT_GT(second, 0);
    EXPECT_GT(first, 2 * second);
    EXPECT_LT(first, 4 * second);

    EXPECT_GE(rows_with_long_dark_runs(c), 1) << "dashed budget line expected";
    chart.reference_line.reset();
    EXPECT_EQ(rows_with_long_dark_runs(draw_bar_chart(chart, 600, 400)), 0);

    chart.log_y = true;
    chart.values[1].push_back(0);  // not drawable on a log axis; must not break the chart
    EXPECT_NO_THROW(draw_bar_chart(chart, 600, 400));
}

}  // namespace
}  // namespace voltex

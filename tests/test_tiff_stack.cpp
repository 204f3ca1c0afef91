// TIFF stacks: slices of the real engine CT written with libtiff in every layout the reader
// takes (8/16-bit, signed, float, compressed, tiled, multi-page), read back voxel for voxel;
// inconsistent stacks and broken files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "slice_writers.h"
#include "test_support.h"
#include "util/error.h"
#include "volume/read_volume.h"
#include "volume/resample.h"
#include "volume/tiff_stack_reader.h"

namespace fs = std::filesystem;
using namespace voltex;
using voltex::test::TiffOptions;
using voltex::test::TiffPage;
using voltex::test::write_tiff;

using voltex::test::expect_error;
using voltex::test::TempDir;

namespace {


// 48x40x12 of the engine block (u8, 0..255), read once.
const Volume& engine_crop() {
    static const Volume v = crop(read_volume(test::shared_data("engine.nii.gz"), nullptr), {100, 90, 60}, {48, 40, 12});
    return v;
}

TiffPage page_of(const Volume& v, uint32_t z, int bits, int format, double scale = 1, double offset = 0) {
    TiffPage p;
    p.width = v.dims[0];
    p.height = v.dims[1];
    p.bits = bits;
    p.sample_format = format;
    for (uint32_t y = 0; y < v.dims[1]; ++y)
        for (uint32_t x = 0; x < v.dims[0]; ++x) p.values.push_back(v.at(x, y, z) * scale + offset);
    return p;
}

std::string slice_name(uint32_t z) {
    std::string s = "slice";  // appended, see test_dicom.cpp's numbered()
    s += std::to_string(z);
    s += ".tif";
    return s;
}

void expect_same(const Volume& got, const Volume& want, double scale = 1, double offset = 0) {
    ASSERT_EQ(got.dims, want.dims);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < want.sample_count(); ++i) {
        const float expected = float(want.value(i) * scale + offset);
        if (got.value(i) != expected && bad++ < 5) ADD_FAILURE() << "voxel " << i << ": " << got.value(i) << " != " << expected;
    }
    EXPECT_EQ(bad, 0u);
}


ReadOptions with_spacing(std::array<double, 3> spacing) {
    ReadOptions o;
    o.raw = RawOptions{};
    o.raw->spacing = spacing;
    return o;
}

#define REQUIRE_ENGINE() VOLTEX_REQUIRE_FILE(test::shared_data("engine.nii.gz"))

}  // namespace

TEST(TiffStack, NaturalOrder) {
    EXPECT_TRUE(natural_less("slice2.tif", "slice10.tif"));
    EXPECT_FALSE(natural_less("slice10.tif", "slice2.tif"));
    EXPECT_TRUE(natural_less("a_009", "a_10"));
    EXPECT_TRUE(natural_less("img1_2", "img1_10"));
    EXPECT_TRUE(natural_less("a", "b"));
    EXPECT_TRUE(natural_less("x1", "x1a"));
    EXPECT_FALSE(natural_less("x1", "x1"));
    EXPECT_TRUE(natural_less("s99999999999999999999998", "s99999999999999999999999"));  // past 64 bits
    EXPECT_NE(natural_less("s01", "s1"), natural_less("s1", "s01"));                    // a strict order
}

// Twelve 8-bit slices named slice0..slice11 (lexical order would put slice10 after slice1),
// spacing from --raw-spacing.
TEST(TiffStack, EightBitSlicesInNaturalOrder) {
    REQUIRE_ENGINE();
    const Volume& src = engine_crop();
    TempDir dir;
    for (uint32_t z = 0; z < src.dims[2]; ++z) write_tiff(dir.file(slice_name(z)), {page_of(src, z, 8, 1)});
    std::ofstream(dir.file("notes.txt")) << "not a slice";  // other files are ignored
    const Volume v = read_volume(dir.str(), with_spacing({0.1, 0.1, 0.25}));
    expect_same(v, src);
    EXPECT_EQ(v.type(), VoxelType::U8);
    EXPECT_EQ(v.spacing, (std::array<double, 3>{0.1, 0.1, 0.25}));
    EXPECT_EQ(v.source, dir.str());
}

TEST(TiffStack, SixteenBitSignedFloatCompressedAndTiled) {
    REQUIRE_ENGINE();
    const Volume& src = engine_crop();
    struct Case {
        int bits, format;
        double scale, offset;
        TiffOptions options;
        VoxelType type;
    };
    const Case cases[] = {
        {16, 1, 200, 7, {}, VoxelType::U16},
        {16, 2, 100, -12000, {5 /* LZW */, 0}, VoxelType::I16},
        {32, 3, 0.25, -3.5, {8 /* deflate */, 0}, VoxelType::F32},
        {16, 1, 1, 0, {8, 16 /* tiles of 16 */}, VoxelType::U16},
        {8, 2, 1, -128, {1, 32}, VoxelType::I8},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(std::to_string(c.bits) + "/" + std::to_string(c.format) + " compression " +
                     std::to_string(c.options.compression) + " tile " + std::to_string(c.options.tile));
        TempDir dir;
        for (uint32_t z = 0; z < src.dims[2]; ++z) {
            write_tiff(dir.file(slice_name(z)), {page_of(src, z, c.bits, c.format, c.scale, c.offset)}, c.options);
        }
        const Volume v = read_volume(dir.str(), ReadOptions{});
        expect_same(v, src, c.scale, c.offset);
        EXPECT_EQ(v.type(), c.type);
        EXPECT_EQ(v.spacing, (std::array<double, 3>{1, 1, 1}));
    }
}

TEST(TiffStack, MultiPageFile) {
    REQUIRE_ENGINE();
    const Volume& src = engine_crop();
    TempDir dir;
    std::vector<TiffPage> pages;
    for (uint32_t z = 0; z < src.dims[2]; ++z) pages.push_back(page_of(src, z, 16, 1));
    write_tiff(dir.file("stack.tiff"), pages, {5, 0});
    expect_same(read_volume(dir.file("stack.tiff"), ReadOptions{}), src);

    std::ifstream in(dir.file("stack.tiff"), std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    expect_same(read_tiff_pages(bytes, "memory"), src);
}

TEST(TiffStack, SlicesMustAgree) {
    REQUIRE_ENGINE();
    const Volume& src = engine_crop();
    TempDir dir;
    for (uint32_t z = 0; z < 4; ++z) write_tiff(dir.file(slice_name(z)), {page_of(src, z, 8, 1)});
    const Volume small = crop(src, {0, 0, 0}, {40, 40, 1});
    write_tiff(dir.file(slice_name(4)), {page_of(small, 0, 8, 1)});
    expect_error([&] { read_volume(dir.str(), ReadOptions{}); },
                 {"slice4.tif", "40x40 u8", "slice0.tif", "48x40x1 u8", "every slice must agree"});

    write_tiff(dir.file(slice_name(4)), {page_of(src, 4, 16, 1)});
    expect_error([&] { read_volume(dir.str(), ReadOptions{}); }, {"slice4.tif", "u16", "u8"});

    std::ofstream(dir.file(slice_name(4))) << "truncated by a full disk";
    expect_error([&] { read_volume(dir.str(), ReadOptions{}); }, {"slice4.tif", "not a TIFF file"});
}

TEST(TiffStack, UnsupportedAndBrokenFiles) {
    TempDir dir;
    TiffPage rgb;
    rgb.width = rgb.height = 4;
    rgb.samples = 3;
    rgb.values.assign(48, 1);
    write_tiff(dir.file("rgb.tif"), {rgb});
    expect_error([&] { read_volume(dir.file("rgb.tif"), ReadOptions{}); }, {"rgb.tif", "SamplesPerPixel", "3"});

    TiffPage wide;
    wide.width = wide.height = 4;
    wide.bits = 32;
    wide.sample_format = 1;
    wide.values.assign(16, 1);
    write_tiff(dir.file("u32.tif"), {wide});
    expect_error([&] { read_volume(dir.file("u32.tif"), ReadOptions{}); }, {"u32.tif", "BitsPerSample/SampleFormat", "32/1"});

    TiffPage zstd;
    zstd.width = zstd.height = 4;
    zstd.values.assign(16, 3);
    write_tiff(dir.file("zstd.tif"), {zstd}, {50000 /* ZSTD */, 0});
    expect_error([&] { read_volume(dir.file("zstd.tif"), ReadOptions{}); }, {"zstd.tif", "Compression", "50000"});

    TiffPage ok;
    ok.width = 64;
    ok.height = 64;
    ok.values.assign(64 * 64, 9);
    write_tiff(dir.file("ok.tif"), {ok});
    std::ifstream in(dir.file("ok.tif"), std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    for (std::size_t cut : {std::size_t(3), std::size_t(8), std::size_t(200), bytes.size() / 2, bytes.size() - 5}) {
        EXPECT_THROW(read_tiff_pages(std::span(bytes.data(), cut), "cut"), Error) << cut;
    }
    std::vector<uint8_t> garbage = bytes;
    for (std::size_t i = 8; i < garbage.size(); i += 7) garbage[i] ^= 0x5A;
    EXPECT_THROW(read_tiff_pages(garbage, "garbage"), Error);

    expect_error([&] { read_volume(dir.str() + "/none.tif", ReadOptions{}); }, {"none.tif"});
    EXPECT_TRUE(has_tiff_magic(bytes));
    EXPECT_FALSE(has_tiff_magic(std::vector<uint8_t>{'I', 'I', 42}));
}

TEST(TiffStack, FolderWithBothKindsIsAnError) {
    TempDir dir;
    TiffPage p;
    p.width = p.height = 2;
    p.values.assign(4, 0);
    write_tiff(dir.file("a.tif"), {p});
    std::vector<uint8_t> dicm(132, 0);
    dicm[128] = 'D', dicm[129] = 'I', dicm[130] = 'C', dicm[131] = 'M';
    std::ofstream(dir.file("b.dcm"), std::ios::binary).write(reinterpret_cast<const char*>(dicm.data()), 132);
    expect_error([&] { read_volume(dir.str(), ReadOptions{}); }, {"both DICOM and TIFF"});
}

TEST(TiffStack, CliRawSpacingAlone) {
    REQUIRE_ENGINE();
    TempDir dir;
    for (uint32_t z = 0; z < 3; ++z) write_tiff(dir.file(slice_name(z)), {page_of(engine_crop(), z, 8, 1)});
    const std::string out = dir.file("out.txt");
    const std::string cmd = std::string(VOLTEX_CLI) + " info " + dir.str() + " --raw-spacing 0.5,0.5,2 > " + out + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(out);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    EXPECT_NE(text.find("48 x 40 x 3"), std::string::npos) << text;
    EXPECT_NE(text.find("0.5"), std::string::npos) << text;
}

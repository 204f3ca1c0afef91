// Volume readers, writer, phantoms, resampling and info: real files where the data is there,
// hand-built files for every format corner and every way a file can be broken.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "test_support.h"
#include "util/atomic_file.h"
#include "classify/scalar_fields.h"
#include "util/error.h"
#include "volume/file_bytes.h"
#include "volume/nifti_reader.h"
#include "volume/nrrd_reader.h"
#include "volume/nrrd_writer.h"
#include "volume/phantoms.h"
#include "volume/raw_reader.h"
#include "volume/read_volume.h"
#include "volume/resample.h"
#include "volume/volume.h"
#include "volume/volume_info.h"

namespace fs = std::filesystem;
using namespace voltex;
using voltex::test::expect_error;

namespace {

const std::string kSharedData = VOLTEX_SOURCE_DIR "/../shared/data";
const std::string kCh2Better = "/usr/share/mricron/templates/ch2better.nii.gz";

// ---- helpers ------------------------------------------------------------------------------

// A fresh folder under the system temp dir, removed with everything in it at scope exit.
struct TempDir {
    fs::path path;
    TempDir() {
        std::random_device rd;
        path = fs::temp_directory_path() /
               ("voltex-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    ASSERT_TRUE(out.good()) << path;
}

void write_text(const std::string& path, const std::string& text) {
    write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
}

std::vector<uint8_t> read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> gzip(const std::vector<uint8_t>& data) {
    z_stream zs{};
    EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::vector<uint8_t> out(deflateBound(&zs, uLong(data.size())) + 64);
    zs.next_in = const_cast<Bytef*>(data.data());
    zs.avail_in = uInt(data.size());
    zs.next_out = out.data();
    zs.avail_out = uInt(out.size());
    EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

std::vector<uint8_t> concat(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// Appends little- or big-endian numbers.
struct Packer {
    bool big_endian = false;
    std::vector<uint8_t> bytes;

    void u8(uint8_t v) { bytes.push_back(v); }
    void u16(uint16_t v) {
        if (big_endian) {
            u8(uint8_t(v >> 8));
            u8(uint8_t(v & 0xff));
        } else {
            u8(uint8_t(v & 0xff));
            u8(uint8_t(v >> 8));
        }
    }
    void i16(int16_t v) { u16(static_cast<uint16_t>(v)); }
    void u32(uint32_t v) {
        if (big_endian) {
            u16(uint16_t(v >> 16));
            u16(uint16_t(v & 0xffff));
        } else {
            u16(uint16_t(v & 0xffff));
            u16(uint16_t(v >> 16));
        }
    }
    void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
};

// A NIfTI-1 single-file header with the fields the reader looks at; everything else zero.
struct NiftiSpec {
    bool big_endian = false;
    int32_t sizeof_hdr = 348;
    std::array<int16_t, 8> dim{3, 1, 1, 1, 1, 1, 1, 1};
    int16_t datatype = 2;
    int16_t bitpix = 8;
    std::array<float, 8> pixdim{1, 1, 1, 1, 1, 1, 1, 1};
    float vox_offset = 352;
    float scl_slope = 0;
    float scl_inter = 0;
    int16_t qform_code = 0;
    int16_t sform_code = 0;
    std::array<float, 3> quatern{0, 0, 0};  // b, c, d
    std::array<float, 3> qoffset{0, 0, 0};
    std::array<float, 12> srow{};
    std::string magic = std::string("n+1\0", 4);
};

std::vector<uint8_t> nifti_header(const NiftiSpec& s) {
    Packer p{s.big_endian, {}};
    p.u32(uint32_t(s.sizeof_hdr));
    p.bytes.resize(40, 0);
    for (int16_t d : s.dim) p.i16(d);
    p.bytes.resize(70, 0);
    p.i16(s.datatype);
    p.i16(s.bitpix);
    p.i16(0);  // slice_start
    for (float x : s.pixdim) p.f32(x);
    p.f32(s.vox_offset);
    p.f32(s.scl_slope);
    p.f32(s.scl_inter);
    p.bytes.resize(252, 0);
    p.i16(s.qform_code);
    p.i16(s.sform_code);
    for (float x : s.quatern) p.f32(x);
    for (float x : s.qoffset) p.f32(x);
    for (float x : s.srow) p.f32(x);
    p.bytes.resize(344, 0);
    for (char c : s.magic) p.u8(uint8_t(c));
    // Extension flag bytes and padding up to vox_offset.
    p.bytes.resize(std::max<std::size_t>(348, std::size_t(s.vox_offset)), 0);
    return p.bytes;
}

Volume small_volume(VoxelType type, std::array<uint32_t, 3> dims = {5, 4, 3}) {
    std::vector<float> values(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
    for (std::size_t i = 0; i < values.size(); ++i) {
        const float k = float(i);
        switch (type) {
            case VoxelType::U8: values[i] = float((i * 37) % 256); break;
            case VoxelType::I8: values[i] = float(int(i * 37 % 256) - 128); break;
            case VoxelType::I16: values[i] = k * 517.0f - 30000.0f; break;
            case VoxelType::U16: values[i] = i == 0 ? 65535.0f : k * 1021.0f; break;
            case VoxelType::F32: values[i] = k * 0.37f - 3.5f; break;
        }
    }
    Volume v = volume_of(dims, type, values);
    v.spacing = {0.5, 0.75, 2.0};
    v.origin = {-10.0, 3.25, 7.0};
    v.source = "test";
    return v;
}

// Same dims, type, geometry, rescale and stored samples (the variant compares type and bytes).
void expect_same_volume(const Volume& a, const Volume& b) {
    EXPECT_EQ(a.dims, b.dims);
    EXPECT_EQ(a.type(), b.type());
    for (int i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(a.spacing[i], b.spacing[i]) << "axis " << i;
        EXPECT_DOUBLE_EQ(a.origin[i], b.origin[i]) << "axis " << i;
    }
    EXPECT_EQ(a.rescale.slope, b.rescale.slope);
    EXPECT_EQ(a.rescale.intercept, b.rescale.intercept);
    EXPECT_TRUE(a.samples == b.samples);
}

// ---- real files ---------------------------------------------------------------------------

TEST(RealFiles, Ch2BetterNifti) {
    VOLTEX_REQUIRE(fs::exists(kCh2Better), kCh2Better << " (package mricron-data)");
    const Volume v = read_volume(kCh2Better, nullptr);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{301, 370, 316}));
    EXPECT_EQ(v.type(), VoxelType::U8);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(v.spacing[i], 0.5);
    // qform_code 1, qoffset (-75, -107, -69.5) = centre of voxel 0; origin is its corner.
    EXPECT_DOUBLE_EQ(v.origin[0], -75.25);
    EXPECT_DOUBLE_EQ(v.origin[1], -107.25);
    EXPECT_DOUBLE_EQ(v.origin[2], -69.75);
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, 0.0f);
    EXPECT_EQ(r.max, 130.0f);  // a uint8 template that only uses 0..130
    EXPECT_EQ(v.source, kCh2Better);
}

TEST(RealFiles, EngineNifti) {
    const std::string path = kSharedData + "/engine.nii.gz";
    VOLTEX_REQUIRE(fs::exists(path), path);
    const Volume v = read_volume(path, nullptr);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{256, 256, 128}));
    EXPECT_EQ(v.type(), VoxelType::U8);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(v.spacing[i], 1.0);
    EXPECT_DOUBLE_EQ(v.origin[0], -127.5);
    EXPECT_DOUBLE_EQ(v.origin[1], -127.5);
    EXPECT_DOUBLE_EQ(v.origin[2], -64.5);
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, 0.0f);
    EXPECT_EQ(r.max, 255.0f);
    double sum = 0;
    std::size_t zeros = 0;
    for (float x : values_of(v)) {
        sum += x;
        zeros += x == 0;
    }
    EXPECT_NEAR(sum / double(v.sample_count()), 20.69, 0.01);  // data README: mean 20.7
    EXPECT_NEAR(double(zeros) / double(v.sample_count()), 0.81, 0.005);
}

TEST(RealFiles, CTheadRawBigEndian) {
    const std::string path = kSharedData + "/CThead_256x256x113_int16be.raw.gz";
    VOLTEX_REQUIRE(fs::exists(path), path);
    RawOptions o;
    o.dims = {256, 256, 113};
    o.type = VoxelType::I16;
    o.big_endian = true;
    o.spacing = {1, 1, 2};
    const Volume v = read_volume(path, &o);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{256, 256, 113}));
    EXPECT_EQ(v.type(), VoxelType::I16);
    EXPECT_DOUBLE_EQ(v.spacing[2], 2.0);
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, 0.0f);
    EXPECT_EQ(r.max, 3272.0f);
    double sum = 0;
    for (float x : values_of(v)) sum += x;
    EXPECT_NEAR(sum / double(v.sample_count()), 379.5, 0.1);

    expect_error([&] { read_volume(path, nullptr); }, {path, "--raw-dims", "--raw-type"});
    o.dims = {256, 256, 112};  // one slice short of the file
    expect_error([&] { read_volume(path, &o); }, {path, "more than", "do not match"});
}

// ---- file bytes ---------------------------------------------------------------------------

TEST(FileBytes, PlainGzipMultiMemberAndLimits) {
    TempDir dir;
    std::vector<uint8_t> data(100000);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = uint8_t(i * 7 + i / 300);
    write_bytes(dir.file("plain.bin"), data);
    write_bytes(dir.file("data.gz"), gzip(data));
    EXPECT_EQ(read_file_bytes(dir.file("plain.bin"), data.size()), data);
    EXPECT_EQ(read_file_bytes(dir.file("data.gz"), data.size()), data);
    // Gunzip::Never hands back the compressed bytes as stored.
    EXPECT_EQ(read_file_bytes(dir.file("data.gz"), 1 << 20, Gunzip::Never), gzip(data));

    // Two concatenated members read as one stream, as gunzip does.
    const std::vector<uint8_t> half(data.begin(), data.begin() + 5000);
    write_bytes(dir.file("two.gz"), concat(gzip(half), gzip(half)));
    EXPECT_EQ(read_file_bytes(dir.file("two.gz"), 10000), concat(half, half));

    // The limit stops inflation early and says that more follows.
    const BytesPrefix p = read_file_prefix(dir.file("data.gz"), 1000);
    EXPECT_EQ(p.bytes.size(), 1000u);
    EXPECT_TRUE(p.more_follows);
    EXPECT_TRUE(std::equal(p.bytes.begin(), p.bytes.end(), data.begin()));
    const BytesPrefix q = read_file_prefix(dir.file("plain.bin"), data.size());
    EXPECT_FALSE(q.more_follows);
    const BytesPrefix skipped = read_file_prefix(dir.file("plain.bin"), 10, Gunzip::Never, 99995);
    EXPECT_EQ(skipped.bytes, std::vector<uint8_t>(data.end() - 5, data.end()));
    expect_error([&] { read_file_bytes(dir.file("plain.bin"), 99999); }, {"plain.bin", "larger"});
    expect_error([&] { read_file_bytes(dir.file("plain.bin"), 10, Gunzip::Required); },
                 {"plain.bin", "not gzip"});
}

// libdeflate (whole buffers) and zlib (streaming) give the same bytes and the same verdicts:
// one member, several, a limit below the content; a trailer that lies about the size and
// corrupt data are errors worded by zlib.
TEST(FileBytes, LibdeflateAndZlibAgree) {
    std::vector<uint8_t> data(300000);
    std::mt19937 rng(7);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = uint8_t((i / 97) * 3 + (rng() % 4));
    const std::vector<uint8_t> one = gzip(data);
    const std::vector<uint8_t> half(data.begin(), data.begin() + 1000);
    const std::vector<uint8_t> two = concat(gzip(half), gzip(data));
    std::vector<uint8_t> lying = one;  // ISIZE says 10 bytes fewer
    lying[lying.size() - 4] = uint8_t(lying[lying.size() - 4] - 10);
    struct Case {
        const char* name;
        const std::vector<uint8_t>* gz;
        std::size_t limit;
    };
    for (const Case& c : {Case{"one member", &one, data.size()}, Case{"two members", &two, data.size() + 1000},
                          Case{"limit below the content", &one, 5000}}) {
        SCOPED_TRACE(c.name);
        const BytesPrefix a = gunzip_prefix(*c.gz, c.limit, "x.gz", Inflater::Auto);
        const BytesPrefix z = gunzip_prefix(*c.gz, c.limit, "x.gz", Inflater::Zlib);
        EXPECT_EQ(a.bytes, z.bytes);
        EXPECT_EQ(a.more_follows, z.more_follows);
        EXPECT_EQ(a.bytes.size(), std::min(c.limit, c.gz == &two ? data.size() + 1000 : data.size()));
    }
    std::vector<uint8_t> corrupt = one;
    for (std::size_t i = 100; i < 140; ++i) corrupt[i] ^= 0x5a;
    for (Inflater inf : {Inflater::Auto, Inflater::Zlib}) {
        expect_error([&] { gunzip_prefix(corrupt, data.size(), "bad.gz", inf); }, {"bad.gz", "corrupt gzip data"});
        expect_error([&] { gunzip_prefix(lying, data.size(), "lying.gz", inf); }, {"lying.gz", "corrupt gzip data"});
    }
}

TEST(FileBytes, DecompressionBombStopsAtLimit) {
    TempDir dir;
    // 64 MiB of zeros compress to ~64 KiB; asking for at most 1 MiB must not inflate it all.
    write_bytes(dir.file("bomb.gz"), gzip(std::vector<uint8_t>(std::size_t(64) << 20, 0)));
    EXPECT_LT(fs::file_size(dir.file("bomb.gz")), 200000u);
    expect_error([&] { read_file_bytes(dir.file("bomb.gz"), 1 << 20); }, {"bomb.gz", "larger"});
    const BytesPrefix p = read_file_prefix(dir.file("bomb.gz"), 1 << 20);
    EXPECT_EQ(p.bytes.size(), std::size_t(1) << 20);
    EXPECT_TRUE(p.more_follows);
}

TEST(FileBytes, MissingTruncatedAndCorrupt) {
    TempDir dir;
    expect_error([&] { read_file_bytes(dir.file("nope.raw"), 10); },
                 {"nope.raw", "cannot open", "No such file"});
    expect_error([&] { read_file_bytes(dir.path.string(), 10); }, {"is a directory"});

    std::vector<uint8_t> data(50000);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = uint8_t((i * i) >> 3);
    std::vector<uint8_t> gz = gzip(data);
    write_bytes(dir.file("cut.gz"),
                std::vector<uint8_t>(gz.begin(), gz.begin() + long(gz.size() / 2)));
    expect_error([&] { read_file_bytes(dir.file("cut.gz"), 1 << 20); },
                 {"cut.gz", "truncated gzip"});
    std::vector<uint8_t> bad = gz;
    bad[2] = 7;  // compression method: only 8 (deflate) exists
    write_bytes(dir.file("bad.gz"), bad);
    expect_error([&] { read_file_bytes(dir.file("bad.gz"), 1 << 20); }, {"bad.gz", "corrupt gzip"});
    write_bytes(dir.file("magic-only.gz"), {0x1f, 0x8b});
    expect_error([&] { read_file_bytes(dir.file("magic-only.gz"), 1 << 20); },
                 {"magic-only.gz", "truncated gzip"});
}

// ---- volume basics ------------------------------------------------------------------------

TEST(VolumeBasics, NamesSizesAndDims) {
    EXPECT_STREQ(voxel_type_name(VoxelType::U8), "u8");
    EXPECT_STREQ(voxel_type_name(VoxelType::I16), "i16");
    EXPECT_STREQ(voxel_type_name(VoxelType::U16), "u16");
    EXPECT_STREQ(voxel_type_name(VoxelType::F32), "f32");
    EXPECT_EQ(voxel_type_size(VoxelType::U8), 1u);
    EXPECT_EQ(voxel_type_size(VoxelType::I16), 2u);
    EXPECT_EQ(voxel_type_size(VoxelType::U16), 2u);
    EXPECT_EQ(voxel_type_size(VoxelType::F32), 4u);

    EXPECT_NO_THROW(check_dims({256, 256, 113}, "a"));
    EXPECT_NO_THROW(check_dims({1 << 11, 1 << 10, 1 << 10}, "a"));  // exactly kMaxVoxels
    expect_error([] { check_dims({0, 12, 5}, "f.nrrd"); }, {"f.nrrd: dims 0x12x5"});
    expect_error([] { check_dims({-3, 4, 5}, "f.nrrd"); }, {"dims -3x4x5"});
    expect_error([] { check_dims({1 << 11, 1 << 10, (1 << 10) + 1}, "f"); }, {"more than"});
    const int64_t huge = int64_t(1) << 40;  // product overflows int64
    expect_error([&] { check_dims({huge, huge, huge}, "f"); }, {"more than"});

    Volume v;
    v.dims = {3, 1, 1};
    v.samples = std::vector<float>{2.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()};
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, -1.0f);
    EXPECT_EQ(r.max, 2.0f);
    v.source = "nan.raw";
    expect_error([&] { check_finite_values(v); },
                 {"nan.raw: 1 voxels are NaN or Inf; voltex needs finite values"});

    EXPECT_EQ(parse_voxel_type("u8"), VoxelType::U8);
    EXPECT_EQ(parse_voxel_type("uint8"), VoxelType::U8);
    EXPECT_EQ(parse_voxel_type("i16"), VoxelType::I16);
    EXPECT_EQ(parse_voxel_type("int16"), VoxelType::I16);
    EXPECT_EQ(parse_voxel_type("u16"), VoxelType::U16);
    EXPECT_EQ(parse_voxel_type("uint16"), VoxelType::U16);
    EXPECT_EQ(parse_voxel_type("f32"), VoxelType::F32);
    EXPECT_EQ(parse_voxel_type("float"), VoxelType::F32);
    expect_error([] { parse_voxel_type("int32"); }, {"'int32'", "u8, i8, i16, u16 or f32"});
}

// ---- raw ----------------------------------------------------------------------------------

TEST(RawReader, LittleBigGzipAndOffset) {
    TempDir dir;
    Packer le{false, {0, 0, 0}};  // 3 bytes of offset
    Packer be{true, {}};
    for (int i = 0; i < 24; ++i) {
        le.u16(uint16_t(i * 2731));
        be.u16(uint16_t(i * 2731));
    }
    write_bytes(dir.file("le.raw"), le.bytes);
    write_bytes(dir.file("be.raw.gz"), gzip(be.bytes));
    RawOptions o;
    o.dims = {4, 3, 2};
    o.type = VoxelType::U16;
    o.offset = 3;
    o.spacing = {0.5, 1, 3};
    const Volume a = read_volume(dir.file("le.raw"), &o);
    o.offset = 0;
    o.big_endian = true;
    const Volume b = read_volume(dir.file("be.raw.gz"), &o);
    ASSERT_EQ(a.sample_count(), 24u);
    for (int i = 0; i < 24; ++i) EXPECT_EQ(a.value(i), float(uint16_t(i * 2731)));
    EXPECT_EQ(values_of(a), values_of(b));
    EXPECT_DOUBLE_EQ(a.spacing[2], 3.0);
    EXPECT_EQ(a.at(3, 2, 1), float(uint16_t(23 * 2731)));

    // The same bytes as i16 are signed.
    o.type = VoxelType::I16;
    const Volume c = read_raw(dir.file("be.raw.gz"), o);
    EXPECT_EQ(c.value(23), float(int16_t(uint16_t(23 * 2731))));
    EXPECT_LT(c.value(23), 0.0f);
}

// Every reader that takes raw samples (raw, NRRD, NIfTI) into every native type, both byte
// orders: the stored samples come back bit for bit in the file's own type (no float copy), the
// extremes of each type included.
TEST(NativeTypes, EveryReaderEveryTypeBothEndians) {
    TempDir dir;
    struct Case {
        VoxelType type;
        const char* nrrd;
        int16_t nifti, bitpix;
        std::vector<double> values;  // 8 samples
    };
    const std::vector<Case> cases = {
        {VoxelType::U8, "uchar", 2, 8, {0, 1, 127, 128, 200, 254, 255, 7}},
        {VoxelType::I8, "signed char", 256, 8, {-128, -1, 0, 1, 127, -100, 55, 3}},
        {VoxelType::U16, "ushort", 512, 16, {0, 1, 255, 256, 32768, 65534, 65535, 4097}},
        {VoxelType::I16, "short", 4, 16, {-32768, -1, 0, 1, 32767, -1024, 3071, 258}},
        {VoxelType::F32, "float", 16, 32, {-3.4e38, -1.25, 0, 1e-38, 0.1, 3.4e38, 65536.5, -7}},
    };
    for (const Case& c : cases)
        for (bool big : {false, true}) {
            SCOPED_TRACE(std::string(voxel_type_name(c.type)) + (big ? " big" : " little"));
            Packer samples{big, {}};
            for (double x : c.values) {
                switch (c.type) {
                    case VoxelType::U8: samples.u8(uint8_t(x)); break;
                    case VoxelType::I8: samples.u8(uint8_t(int8_t(x))); break;
                    case VoxelType::U16: samples.u16(uint16_t(x)); break;
                    case VoxelType::I16: samples.i16(int16_t(x)); break;
                    case VoxelType::F32: samples.f32(float(x)); break;
                }
            }
            Volume want = volume_of({2, 2, 2}, c.type, std::vector<float>(c.values.begin(), c.values.end()));
            const std::string name = std::string(voxel_type_name(c.type)) + (big ? "-be" : "-le");
            std::vector<Volume> got;
            // raw
            write_bytes(dir.file(name + ".raw"), samples.bytes);
            RawOptions o;
            o.dims = {2, 2, 2};
            o.type = c.type;
            o.big_endian = big;
            got.push_back(read_volume(dir.file(name + ".raw"), &o));
            // NRRD, attached data
            std::string header = std::string("NRRD0004\ntype: ") + c.nrrd + "\ndimension: 3\nsizes: 2 2 2\n" +
                                 "encoding: raw\nendian: " + (big ? "big" : "little") + "\n\n";
            std::vector<uint8_t> nrrd(header.begin(), header.end());
            nrrd.insert(nrrd.end(), samples.bytes.begin(), samples.bytes.end());
            write_bytes(dir.file(name + ".nrrd"), nrrd);
            got.push_back(read_volume(dir.file(name + ".nrrd"), nullptr));
            // NIfTI
            NiftiSpec n;
            n.big_endian = big;
            n.dim = {3, 2, 2, 2, 1, 1, 1, 1};
            n.datatype = c.nifti;
            n.bitpix = c.bitpix;
            Packer nii{big, nifti_header(n)};
            nii.bytes.insert(nii.bytes.end(), samples.bytes.begin(), samples.bytes.end());
            write_bytes(dir.file(name + ".nii"), nii.bytes);
            got.push_back(read_volume(dir.file(name + ".nii"), nullptr));
            for (const Volume& v : got) {
                SCOPED_TRACE(v.source);
                EXPECT_EQ(v.type(), c.type);
                EXPECT_TRUE(v.samples == want.samples);
                EXPECT_EQ(v.sample_bytes(), 8 * voxel_type_size(c.type));  // the file's bytes, no more
                EXPECT_TRUE(v.rescale.identity());
                for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(v.value(i), float(c.values[i])) << i;
            }
        }
}

// A rescale is a transform beside the stored samples: crop and resampling keep it, value_range
// and the values follow it (a negative slope flips the range), a scene's rescale composes with
// the file's.
TEST(NativeTypes, RescaleIsATransform) {
    Volume v = volume_of({4, 2, 2}, VoxelType::U8, std::vector<float>{0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 255});
    v.rescale = {-0.5, 100};
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, -27.5f);  // 255 stored
    EXPECT_EQ(r.max, 100.0f);  // 0 stored
    EXPECT_EQ(v.at(1, 0, 0), 95.0f);
    const Volume c = crop(v, {1, 0, 0}, {2, 2, 2});
    EXPECT_EQ(c.type(), VoxelType::U8);
    EXPECT_EQ(c.rescale.slope, -0.5);
    EXPECT_EQ(c.at(0, 0, 0), 95.0f);
    const Volume up = resample_trilinear(v, {8, 2, 2});
    EXPECT_EQ(up.type(), VoxelType::U8);
    EXPECT_EQ(up.rescale.intercept, 100);
    // Interpolated stored values, rounded in the stored type, then rescaled: a linear map
    // commutes with the interpolation up to that rounding (half a stored step, 0.25 here).
    for (uint32_t x = 0; x < 8; ++x) {
        const double p = std::clamp((x + 0.5) / 2 - 0.5, 0.0, 3.0);
        EXPECT_NEAR(up.at(x, 0, 0), 100 - 0.5 * (10 * p), 0.25 + 1e-6) << x;
    }
    expect_error([&] {
        Volume bad = v;
        bad.rescale = {0, 1};
        bad.source = "zero.nii";
        check_finite_values(bad);
    }, {"zero.nii", "slope"});
    // Integers through a rescale that takes the type's ends past float's range: what decides
    // is whether a sample goes there (65535 * 1e35 does, 1 * 1e35 does not).
    Volume wide;
    wide.dims = {2, 1, 1};
    wide.samples = std::vector<uint16_t>{0, 65535};
    wide.rescale = {1e35, 0};
    wide.source = "wide.nii";
    expect_error([&] { check_finite_values(wide); }, {"wide.nii: 1 voxels are NaN or Inf after the rescale"});
    wide.samples = std::vector<uint16_t>{0, 1};
    EXPECT_NO_THROW(check_finite_values(wide));
    wide.rescale = {-2, 100};  // the type's ends finite: nothing to read
    wide.samples = std::vector<uint16_t>{0, 65535};
    EXPECT_NO_THROW(check_finite_values(wide));
}

TEST(RawReader, SizeMismatchesAndBadInput) {
    TempDir dir;
    write_bytes(dir.file("v.raw"), std::vector<uint8_t>(100, 7));
    RawOptions o;
    o.dims = {10, 10, 2};
    o.type = VoxelType::U8;
    expect_error([&] { read_raw(dir.file("v.raw"), o); },
                 {"v.raw", "truncated", "200 bytes", "only 100"});
    o.dims = {10, 3, 3};
    expect_error([&] { read_raw(dir.file("v.raw"), o); }, {"v.raw", "more than the 90 bytes"});
    o.dims = {10, 5, 2};
    o.offset = 1;
    expect_error([&] { read_raw(dir.file("v.raw"), o); }, {"v.raw", "truncated", "offset 1"});
    o.offset = 0;
    EXPECT_NO_THROW(read_raw(dir.file("v.raw"), o));
    o.dims = {10, 0, 2};
    expect_error([&] { read_raw(dir.file("v.raw"), o); }, {"v.raw", "dims 10x0x2"});
    // 2^40 voxels claimed by a 100-byte file: rejected before any allocation.
    o.dims = {1 << 20, 1 << 20, 1};
    expect_error([&] { read_raw(dir.file("v.raw"), o); }, {"v.raw", "more than"});
    o.dims = {10, 5, 2};
    o.spacing = {1, 0, 1};
    expect_error([&] { read_raw(dir.file("v.raw"), o); }, {"v.raw", "spacing"});
    o.spacing = {1, 1, 1};
    expect_error([&] { read_raw(dir.file("missing.raw"), o); }, {"missing.raw", "cannot open"});

    // .raw.gz that is not gzip, and a truncated gzip stream.
    expect_error([&] { read_raw(dir.file("v.raw.gz"), o); }, {"v.raw.gz", "cannot open"});
    write_bytes(dir.file("v.raw.gz"), std::vector<uint8_t>(100, 7));
    expect_error([&] { read_raw(dir.file("v.raw.gz"), o); }, {"v.raw.gz", "not gzip"});
    std::vector<uint8_t> noise(5000);
    std::mt19937 rng(1);
    for (auto& b : noise) b = uint8_t(rng());
    const std::vector<uint8_t> gz = gzip(noise);
    write_bytes(dir.file("cut.raw.gz"), std::vector<uint8_t>(gz.begin(), gz.end() - 100));
    o.dims = {50, 10, 10};
    expect_error([&] { read_raw(dir.file("cut.raw.gz"), o); }, {"cut.raw.gz", "truncated gzip"});
}

TEST(RawReader, NanAndInfRejected) {
    TempDir dir;
    Packer p;
    for (float x : {1.0f, std::numeric_limits<float>::quiet_NaN(), 2.0f,
                    std::numeric_limits<float>::infinity()}) {
        p.f32(x);
    }
    write_bytes(dir.file("nan.raw"), p.bytes);
    RawOptions o;
    o.dims = {2, 2, 1};
    o.type = VoxelType::F32;
    expect_error([&] { read_volume(dir.file("nan.raw"), &o); },
                 {"nan.raw: 2 voxels are NaN or Inf; voltex needs finite values"});
}

TEST(ReadVolume, UnknownExtension) {
    expect_error([] { read_volume("/tmp/scan.mha", nullptr); },
                 {"/tmp/scan.mha", "unknown volume format", ".nii", ".nii.gz", ".nrrd", ".nhdr",
                  ".raw", ".raw.gz"});
}

// ---- NRRD ---------------------------------------------------------------------------------

TEST(Nrrd, RoundTripEveryTypeRawAndGzip) {
    TempDir dir;
    for (VoxelType t : {VoxelType::U8, VoxelType::I8, VoxelType::I16, VoxelType::U16, VoxelType::F32}) {
        for (bool gz : {false, true}) {
            SCOPED_TRACE(std::string(voxel_type_name(t)) + (gz ? " gzip" : " raw"));
            const Volume v = small_volume(t);
            const std::string path = dir.file(std::string("v-") + voxel_type_name(t) +
                                              (gz ? "-gz" : "") + ".nrrd");
            write_nrrd(v, path, gz);
            const Volume back = read_volume(path, nullptr);
            expect_same_volume(v, back);
            EXPECT_EQ(back.source, path);
        }
    }
    // Nothing but the written files is left in the folder (no temp files).
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) {
        EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
        ++files;
    }
    EXPECT_EQ(files, 10);
}

TEST(Nrrd, LargerGzipRoundTrip) {
    TempDir dir;
    const Volume v = make_shepp_logan_3d(40);
    write_nrrd(v, dir.file("sl.nrrd"), true);
    expect_same_volume(v, read_nrrd(dir.file("sl.nrrd")));
    EXPECT_LT(fs::file_size(dir.file("sl.nrrd")), v.sample_count() * 4 / 4);
}

TEST(Nrrd, DetachedBigEndianWithSpaceDirections) {
    TempDir dir;
    Packer data{true, {0xde, 0xad, 0xbe, 0xef}};  // byte skip 4
    for (int i = 0; i < 2 * 3 * 4; ++i) data.i16(int16_t(i * 1000 - 12000));
    write_bytes(dir.file("vol.raw"), data.bytes);
    write_bytes(dir.file("vol.raw.gz"), gzip(data.bytes));
    const std::string header_common =
        "type: signed short\n"
        "dimension: 3\n"
        "space: right-anterior-superior\n"
        "sizes: 2 3 4\n"
        "space directions: (0.6,0.8,0) (-0.8, 0.6, 0) (0,0,2.5)\n"
        "kinds: domain domain domain\n"
        "endian: big\n"
        "byte skip: 4\n"
        "space origin: (1,2,3)\n";
    write_text(dir.file("a.nhdr"), "NRRD0004\n# detached\n" + header_common +
                                        "encoding: raw\ndata file: vol.raw\n");
    write_text(dir.file("b.nhdr"), "NRRD0005\n" + header_common +
                                        "encoding: gz\ndatafile: ./vol.raw.gz\n");
    for (const char* name : {"a.nhdr", "b.nhdr"}) {
        SCOPED_TRACE(name);
        const Volume v = read_volume(dir.file(name), nullptr);
        EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{2, 3, 4}));
        EXPECT_EQ(v.type(), VoxelType::I16);
        EXPECT_NEAR(v.spacing[0], 1.0, 1e-12);
        EXPECT_NEAR(v.spacing[1], 1.0, 1e-12);
        EXPECT_DOUBLE_EQ(v.spacing[2], 2.5);
        EXPECT_NEAR(v.origin[0], 0.5, 1e-12);
        EXPECT_NEAR(v.origin[1], 1.5, 1e-12);
        EXPECT_NEAR(v.origin[2], 1.75, 1e-12);
        // The patient frame: right-anterior-superior turned to LPS (x and y change sign).
        ASSERT_TRUE(v.index_to_patient);
        const glm::dmat4& m = *v.index_to_patient;
        const double expect[3][4] = {{-0.6, 0.8, 0, -1}, {-0.8, -0.6, 0, -2}, {0, 0, 2.5, 3}};
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 4; ++col) EXPECT_NEAR(m[col][row], expect[row][col], 1e-12) << row << "," << col;
        ASSERT_EQ(v.sample_count(), 24u);
        for (int i = 0; i < 24; ++i) EXPECT_EQ(v.value(i), float(i * 1000 - 12000));
    }
}

TEST(Nrrd, OldVersionSpacingsCommentsKeyValuesCrlf) {
    TempDir dir;
    std::string text =
        "NRRD0001\r\n# a comment\r\ncontent: test:thing\r\nmy key:=my: value\r\n"
        "type: unsigned char\r\ndimension: 3\r\nsizes: 3 2 1\r\nspacings: -0.5 nan 4\r\n"
        "encoding: raw\r\n\r\n";
    std::vector<uint8_t> bytes(text.begin(), text.end());
    for (uint8_t i = 0; i < 6; ++i) bytes.push_back(uint8_t(250 + i));
    write_bytes(dir.file("old.nrrd"), bytes);
    const Volume v = read_volume(dir.file("old.nrrd"), nullptr);
    EXPECT_EQ(v.type(), VoxelType::U8);
    EXPECT_EQ(values_of(v), (std::vector<float>{250, 251, 252, 253, 254, 255}));
    EXPECT_DOUBLE_EQ(v.spacing[0], 0.5);  // sign dropped
    EXPECT_DOUBLE_EQ(v.spacing[1], 1.0);  // nan: unknown
    EXPECT_DOUBLE_EQ(v.spacing[2], 4.0);
    EXPECT_DOUBLE_EQ(v.origin[0], 0.0);
}

TEST(Nrrd, ByteSkipMinusOneReadsTheEnd) {
    TempDir dir;
    std::string text = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 1\nencoding: raw\n"
                       "byte skip: -1\ndata file: tail.raw\n";
    write_text(dir.file("t.nhdr"), text);
    write_bytes(dir.file("tail.raw"), {9, 9, 9, 1, 2, 3, 4});
    EXPECT_EQ(values_of(read_nrrd(dir.file("t.nhdr"))), (std::vector<float>{1, 2, 3, 4}));
}

// A valid attached header with one field replaced (or added when absent).
std::string nrrd_header(const std::string& field, const std::string& value) {
    std::vector<std::pair<std::string, std::string>> fields = {
        {"type", "short"}, {"dimension", "3"}, {"sizes", "4 3 2"},
        {"endian", "little"}, {"encoding", "raw"}};
    bool replaced = false;
    for (auto& f : fields) {
        if (f.first == field) {
            f.second = value;
            replaced = true;
        }
    }
    if (!replaced && !field.empty()) fields.emplace_back(field, value);
    std::string text = "NRRD0004\n";
    for (const auto& f : fields) {
        if (!f.second.empty()) text += f.first + ": " + f.second + "\n";
    }
    return text + "\n";
}

void write_nrrd_file(const std::string& path, const std::string& header, std::size_t data_bytes) {
    std::vector<uint8_t> bytes(header.begin(), header.end());
    bytes.resize(bytes.size() + data_bytes, 1);
    write_bytes(path, bytes);
}

TEST(Nrrd, MalformedFiles) {
    TempDir dir;
    const std::string p = dir.file("bad.nrrd");
    auto check = [&](const std::string& field, const std::string& value, std::size_t data,
                     std::initializer_list<std::string> parts) {
        SCOPED_TRACE(field + ": " + value);
        write_nrrd_file(p, nrrd_header(field, value), data);
        expect_error([&] { read_nrrd(p); }, parts);
    };
    write_nrrd_file(p, nrrd_header("", ""), 48);
    ASSERT_NO_THROW(read_nrrd(p));  // the baseline is valid

    write_nrrd_file(p, nrrd_header("type", "double"), 96);
    try {
        read_nrrd(p);
        ADD_FAILURE() << "double accepted";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  p + ": NRRD field 'type': 'double' is not supported (u8, i8, i16, u16, f32)");
    }
    check("type", "int", 96, {"bad.nrrd", "'type'", "'int'"});
    check("type", "block", 48, {"bad.nrrd", "'type'", "'block'"});
    check("", "", 47, {"bad.nrrd", "truncated", "48 bytes"});
    check("", "", 49, {"bad.nrrd", "lies about the size"});
    check("dimension", "4", 48, {"bad.nrrd", "'dimension'", "3D"});
    check("sizes", "4 3", 48, {"bad.nrrd", "'sizes'", "got 2"});
    check("sizes", "0 12 5", 0, {"bad.nrrd", "dims 0x12x5"});
    check("sizes", "4 -3 2", 48, {"bad.nrrd", "dims 4x-3x2"});
    check("sizes", "1048576 1048576 1", 48, {"bad.nrrd", "more than"});
    check("sizes", "4294967296 4294967296 4294967296", 48, {"bad.nrrd", "more than"});
    check("sizes", "4 x 2", 48, {"bad.nrrd", "'sizes'", "'x'"});
    check("encoding", "ascii", 48, {"bad.nrrd", "'encoding'", "'ascii'"});
    check("encoding", "bzip2", 48, {"bad.nrrd", "'encoding'"});
    check("encoding", "", 48, {"bad.nrrd", "'encoding'", "missing"});
    check("endian", "", 48, {"bad.nrrd", "'endian'", "missing"});
    check("endian", "middle", 48, {"bad.nrrd", "'endian'"});
    check("line skip", "2", 48, {"bad.nrrd", "'line skip'"});
    check("space directions", "(1,0,0) (0,1,0)", 48, {"bad.nrrd", "'space directions'"});
    check("space directions", "(1,0) (0,1,0) (0,0,1)", 48, {"bad.nrrd", "'space directions'"});
    check("space origin", "(1,2)", 48, {"bad.nrrd", "'space origin'"});
    check("data file", "LIST", 0, {"bad.nrrd", "LIST"});
    check("encoding", "gzip", 48, {"bad.nrrd", "not gzip"});

    // Truncated gzip payload after an attached header.
    {
        const std::string h = nrrd_header("encoding", "gzip");
        std::vector<uint8_t> noise(48);
        for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = uint8_t(i * 91 + 7);
        const std::vector<uint8_t> gz = gzip(noise);
        std::vector<uint8_t> bytes(h.begin(), h.end());
        bytes.insert(bytes.end(), gz.begin(), gz.begin() + long(gz.size() - 6));
        write_bytes(p, bytes);
        expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "truncated gzip"});
        bytes.assign(h.begin(), h.end());
        bytes.insert(bytes.end(), gz.begin(), gz.end());
        write_bytes(p, bytes);
        EXPECT_NO_THROW(read_nrrd(p));
    }

    // NaN in float data.
    {
        const std::string h = nrrd_header("type", "float");
        Packer data{false, std::vector<uint8_t>(h.begin(), h.end())};
        for (int i = 0; i < 24; ++i) data.f32(i == 5 ? std::nanf("") : float(i));
        write_bytes(p, data.bytes);
        expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "1 voxels are NaN or Inf"});
    }

    write_text(p, "P5\n4 4\n255\n");
    expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "not a NRRD file"});
    write_text(p, "NRRD0004\ntype: short\ndimension: 3\n");  // no blank line, no data file
    expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "no 'data file'"});
    write_text(p, "NRRD0004\ntype short\n\n");
    expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "'type short'"});
    write_bytes(p, gzip(std::vector<uint8_t>(100, 'N')));
    expect_error([&] { read_nrrd(p); }, {"bad.nrrd", "gzip-compressed as a whole"});
}

TEST(Nrrd, DetachedDataProblems) {
    TempDir dir;
    const std::string base = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
    write_text(dir.file("missing.nhdr"), base + "data file: nothere.raw\n");
    expect_error([&] { read_volume(dir.file("missing.nhdr"), nullptr); },
                 {"missing.nhdr", "data file", "nothere.raw", "cannot open"});
    write_text(dir.file("none.nhdr"), base);
    expect_error([&] { read_volume(dir.file("none.nhdr"), nullptr); },
                 {"none.nhdr", "no 'data file'"});
    write_bytes(dir.file("short.raw"), {1, 2, 3});
    write_text(dir.file("short.nhdr"), base + "data file: short.raw\n");
    expect_error([&] { read_volume(dir.file("short.nhdr"), nullptr); },
                 {"short.nhdr", "short.raw", "truncated", "8 bytes"});
    write_text(dir.file("multi.nhdr"), base + "data file: slice%03d.raw 1 2 1\n");
    expect_error([&] { read_volume(dir.file("multi.nhdr"), nullptr); },
                 {"multi.nhdr", "multi-file"});
}

// ---- NIfTI --------------------------------------------------------------------------------

TEST(Nifti, LittleEndianU8WithQform) {
    TempDir dir;
    NiftiSpec s;
    s.dim = {3, 4, 3, 2, 1, 1, 1, 1};
    s.pixdim = {-1, -0.8f, 1.5f, 2, 0, 0, 0, 0};  // pixdim[0] is qfac, negative x spacing
    s.qform_code = 1;
    s.qoffset = {10, -20, 30};
    std::vector<uint8_t> bytes = nifti_header(s);
    for (int i = 0; i < 24; ++i) bytes.push_back(uint8_t(i * 10));
    write_bytes(dir.file("a.nii"), bytes);
    write_bytes(dir.file("a.nii.gz"), gzip(bytes));
    for (const char* name : {"a.nii", "a.nii.gz"}) {
        SCOPED_TRACE(name);
        const Volume v = read_volume(dir.file(name), nullptr);
        EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 3, 2}));
        EXPECT_EQ(v.type(), VoxelType::U8);
        EXPECT_DOUBLE_EQ(v.spacing[0], double(0.8f));
        EXPECT_DOUBLE_EQ(v.spacing[1], 1.5);
        EXPECT_DOUBLE_EQ(v.spacing[2], 2.0);
        EXPECT_DOUBLE_EQ(v.origin[0], 10 - 0.5 * double(0.8f));
        EXPECT_DOUBLE_EQ(v.origin[1], -20.75);
        EXPECT_DOUBLE_EQ(v.origin[2], 29.0);
        EXPECT_EQ(v.at(3, 2, 1), 230.0f);
    }
}

TEST(Nifti, BigEndianI16WithSlope) {
    TempDir dir;
    NiftiSpec s;
    s.big_endian = true;
    s.dim = {3, 2, 2, 2, 1, 1, 1, 1};
    s.datatype = 4;
    s.bitpix = 16;
    s.scl_slope = 2;
    s.scl_inter = -1;
    s.vox_offset = 400;  // room for an extension
    Packer data{true, nifti_header(s)};
    for (int i = 0; i < 8; ++i) data.i16(int16_t(i * 1000 - 4000));
    write_bytes(dir.file("be.nii"), data.bytes);
    const Volume v = read_nifti(dir.file("be.nii"));
    // The stored i16 samples, scl_slope and scl_inter kept as the transform to values.
    EXPECT_EQ(v.type(), VoxelType::I16);
    EXPECT_EQ(v.rescale.slope, 2);
    EXPECT_EQ(v.rescale.intercept, -1);
    EXPECT_EQ(std::get<std::vector<int16_t>>(v.samples)[1], -3000);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(v.value(i), float(i * 1000 - 4000) * 2 - 1);

    // Slope 1 / intercept 0 and slope 0 both mean "no scaling": the type stays i16.
    for (float slope : {1.0f, 0.0f}) {
        s.scl_slope = slope;
        s.scl_inter = 0;
        Packer d2{true, nifti_header(s)};
        for (int i = 0; i < 8; ++i) d2.i16(int16_t(i * 1000 - 4000));
        write_bytes(dir.file("be2.nii"), d2.bytes);
        const Volume w = read_nifti(dir.file("be2.nii"));
        EXPECT_EQ(w.type(), VoxelType::I16);
        EXPECT_EQ(w.value(0), -4000.0f);
    }
}

TEST(Nifti, OtherDatatypesAndFourDimensions) {
    TempDir dir;
    struct Case {
        int16_t datatype;
        VoxelType expected;
        std::function<void(Packer&, int)> put;
        std::function<float(int)> value;
    };
    const std::vector<Case> cases = {
        {512, VoxelType::U16, [](Packer& p, int i) { p.u16(uint16_t(60000 + i)); },
         [](int i) { return float(60000 + i); }},
        {16, VoxelType::F32, [](Packer& p, int i) { p.f32(float(i) * 0.25f - 1); },
         [](int i) { return float(i) * 0.25f - 1; }},
        {256, VoxelType::I8, [](Packer& p, int i) { p.u8(uint8_t(int8_t(-100 + i))); },
         [](int i) { return float(-100 + i); }},
        {8, VoxelType::F32, [](Packer& p, int i) { p.u32(uint32_t(-1000000 + i)); },
         [](int i) { return float(-1000000 + i); }},
    };
    for (const Case& c : cases) {
        for (bool big : {false, true}) {
            SCOPED_TRACE("datatype " + std::to_string(c.datatype) + (big ? " big" : " little"));
            NiftiSpec s;
            s.big_endian = big;
            s.dim = {4, 2, 2, 1, 1, 1, 1, 1};  // 4D with one time point
            s.datatype = c.datatype;
            Packer p{big, nifti_header(s)};
            for (int i = 0; i < 4; ++i) c.put(p, i);
            write_bytes(dir.file("t.nii"), p.bytes);
            const Volume v = read_nifti(dir.file("t.nii"));
            EXPECT_EQ(v.type(), c.expected);
            EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{2, 2, 1}));
            for (int i = 0; i < 4; ++i) EXPECT_EQ(v.value(i), c.value(i));
        }
    }
}

TEST(Nifti, SformOriginWhenNoQform) {
    TempDir dir;
    NiftiSpec s;
    s.dim = {3, 2, 1, 1, 1, 1, 1, 1};
    s.sform_code = 4;
    s.srow = {1, 0, 0, -90, 0, 1, 0, -125, 0, 0, 1, -71};
    std::vector<uint8_t> bytes = nifti_header(s);
    bytes.push_back(1);
    bytes.push_back(2);
    write_bytes(dir.file("s.nii"), bytes);
    const Volume v = read_nifti(dir.file("s.nii"));
    EXPECT_DOUBLE_EQ(v.origin[0], -90.5);
    EXPECT_DOUBLE_EQ(v.origin[1], -125.5);
    EXPECT_DOUBLE_EQ(v.origin[2], -71.5);
}

// The patient frame (LPS) from the sform, else the qform; RAS rows change sign. A rotation
// of 30 degrees about z with spacing 0.5, 0.75, 2 and an offset, written both ways.
TEST(Nifti, PatientFrameFromSformElseQform) {
    TempDir dir;
    const double a = 30.0 * 3.14159265358979323846 / 180.0, c = std::cos(a), sn = std::sin(a);
    const std::array<double, 3> sp{0.5, 0.75, 2.0}, off{10, 20, 30};
    auto write = [&](const std::string& name, const std::function<void(NiftiSpec&)>& f) {
        NiftiSpec s;
        s.dim = {3, 2, 2, 2, 1, 1, 1, 1};
        s.pixdim = {1, float(sp[0]), float(sp[1]), float(sp[2]), 1, 1, 1, 1};
        f(s);
        std::vector<uint8_t> bytes = nifti_header(s);
        bytes.resize(bytes.size() + 8, 7);
        write_bytes(dir.file(name), bytes);
        return read_nifti(dir.file(name));
    };
    const Volume by_sform = write("s.nii", [&](NiftiSpec& s) {
        s.sform_code = 2;
        s.srow = {float(c * sp[0]), float(-sn * sp[1]), 0, float(off[0]),
                  float(sn * sp[0]), float(c * sp[1]), 0, float(off[1]),
                  0, 0, float(sp[2]), float(off[2])};
        s.qform_code = 1;  // a different qform: the sform wins
        s.quatern = {0, 0, 1};
    });
    const Volume by_qform = write("q.nii", [&](NiftiSpec& s) {
        s.qform_code = 1;
        s.quatern = {0, 0, float(std::sin(a / 2))};
        s.qoffset = {float(off[0]), float(off[1]), float(off[2])};
    });
    const Volume flipped = write("f.nii", [&](NiftiSpec& s) {
        s.qform_code = 1;
        s.pixdim[0] = -1;  // qfac: the third axis reversed
        s.quatern = {0, 0, float(std::sin(a / 2))};
    });
    const Volume none = write("n.nii", [](NiftiSpec&) {});
    ASSERT_TRUE(by_sform.index_to_patient && by_qform.index_to_patient && flipped.index_to_patient);
    EXPECT_FALSE(none.index_to_patient) << "pixdim alone is no world frame";
    const glm::dmat4& m = *by_sform.index_to_patient;
    // LPS = diag(-1, -1, 1) * RAS.
    const double expect[3][4] = {{-c * sp[0], sn * sp[1], 0, -off[0]}, {-sn * sp[0], -c * sp[1], 0, -off[1]},
                                 {0, 0, sp[2], off[2]}};
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 4; ++col) {
            EXPECT_NEAR(m[col][row], expect[row][col], 1e-6) << "sform row " << row << " col " << col;
            EXPECT_NEAR((*by_qform.index_to_patient)[col][row], expect[row][col], 1e-6) << "qform row " << row << " col " << col;
        }
    for (int row = 0; row < 3; ++row)
        EXPECT_NEAR((*flipped.index_to_patient)[2][row], -(*by_qform.index_to_patient)[2][row], 1e-6);
}

TEST(Nifti, MalformedFiles) {
    TempDir dir;
    const std::string p = dir.file("bad.nii");
    auto check = [&](const std::function<void(NiftiSpec&)>& edit, std::size_t data,
                     std::initializer_list<std::string> parts) {
        NiftiSpec s;
        s.dim = {3, 4, 3, 2, 1, 1, 1, 1};
        edit(s);
        std::vector<uint8_t> bytes = nifti_header(s);
        bytes.resize(bytes.size() + data, 3);
        write_bytes(p, bytes);
        expect_error([&] { read_volume(p, nullptr); }, parts);
    };
    auto nothing = [](NiftiSpec&) {};
    {  // the baseline is valid
        NiftiSpec s;
        s.dim = {3, 4, 3, 2, 1, 1, 1, 1};
        std::vector<uint8_t> bytes = nifti_header(s);
        bytes.resize(bytes.size() + 24, 3);
        write_bytes(p, bytes);
        ASSERT_NO_THROW(read_volume(p, nullptr));
    }
    check(nothing, 23, {"bad.nii", "truncated", "376 bytes", "only 375"});
    check(nothing, 25, {"bad.nii", "lies about the size"});
    check([](NiftiSpec& s) { s.datatype = 64; }, 24 * 8, {"bad.nii", "datatype 64 (float64)"});
    check([](NiftiSpec& s) { s.datatype = 128; }, 24 * 3, {"bad.nii", "datatype 128 (rgb24)"});
    check([](NiftiSpec& s) { s.dim[0] = 2; }, 24, {"bad.nii", "dim[0] is 2"});
    check([](NiftiSpec& s) { s.dim[0] = 4; s.dim[4] = 3; }, 72, {"bad.nii", "dim[4] is 3"});
    check([](NiftiSpec& s) { s.dim[1] = 0; }, 24, {"bad.nii", "dims 0x3x2"});
    check([](NiftiSpec& s) { s.dim[2] = -3; }, 24, {"bad.nii", "dims 4x-3x2"});
    // 32767^3 voxels claimed in a 400-byte file: rejected before any allocation.
    check([](NiftiSpec& s) { s.dim = {3, 32767, 32767, 32767, 1, 1, 1, 1}; }, 24,
          {"bad.nii", "more than"});
    check([](NiftiSpec& s) { s.sizeof_hdr = 123; }, 24, {"bad.nii", "sizeof_hdr is 123"});
    check([](NiftiSpec& s) { s.sizeof_hdr = 540; }, 24, {"bad.nii", "NIfTI-2"});
    check([](NiftiSpec& s) { s.magic = std::string("ni1\0", 4); }, 24, {"bad.nii", ".hdr/.img"});
    check([](NiftiSpec& s) { s.magic = std::string("abc\0", 4); }, 24, {"bad.nii", "n+1"});
    check([](NiftiSpec& s) { s.vox_offset = 100; }, 24, {"bad.nii", "vox_offset"});
    check([](NiftiSpec& s) { s.vox_offset = 352.5f; }, 24, {"bad.nii", "vox_offset"});

    write_bytes(p, std::vector<uint8_t>(100, 0));
    expect_error([&] { read_nifti(p); }, {"bad.nii", "truncated NIfTI header"});

    // NaN voxels, also when they only appear through scl_slope overflow.
    {
        NiftiSpec s;
        s.dim = {3, 2, 1, 1, 1, 1, 1, 1};
        s.datatype = 16;
        Packer d{false, nifti_header(s)};
        d.f32(1);
        d.f32(std::numeric_limits<float>::quiet_NaN());
        write_bytes(p, d.bytes);
        expect_error([&] { read_nifti(p); }, {"bad.nii: 1 voxels are NaN or Inf"});
        s.scl_slope = 1e38f;
        Packer e{false, nifti_header(s)};
        e.f32(10);
        e.f32(-10);
        write_bytes(p, e.bytes);
        expect_error([&] { read_nifti(p); }, {"bad.nii: 2 voxels are NaN or Inf"});
    }
    // A .nii.gz cut short.
    {
        NiftiSpec s;
        s.dim = {3, 40, 40, 40, 1, 1, 1, 1};
        std::vector<uint8_t> bytes = nifti_header(s);
        std::mt19937 rng(2);
        for (int i = 0; i < 64000; ++i) bytes.push_back(uint8_t(rng()));
        const std::vector<uint8_t> gz = gzip(bytes);
        write_bytes(dir.file("cut.nii.gz"),
                    std::vector<uint8_t>(gz.begin(), gz.begin() + long(gz.size() / 2)));
        expect_error([&] { read_volume(dir.file("cut.nii.gz"), nullptr); },
                     {"cut.nii.gz", "truncated gzip"});
    }
}

// ---- atomic writes ------------------------------------------------------------------------

TEST(AtomicFile, WritesReplacesAndCleansUp) {
    TempDir dir;
    const std::string path = dir.file("out.bin");
    const std::vector<uint8_t> a = {1, 2, 3};
    write_file_atomically(path, a);
    EXPECT_EQ(read_all(path), a);
    write_file_atomically(path, [](std::ostream& out) { out << "replaced"; });
    const std::vector<uint8_t> text = read_all(path);
    EXPECT_EQ(std::string(text.begin(), text.end()), "replaced");

    // A writer that fails leaves the old file untouched and no temp file behind.
    EXPECT_THROW(write_file_atomically(path,
                                       [](std::ostream& out) {
                                           out << "partial";
                                           throw Error("writer gave up");
                                       }),
                 Error);
    expect_error([&] {
        write_file_atomically(path, [](std::ostream&) { throw std::runtime_error("boom"); });
    }, {"out.bin", "boom"});
    const std::vector<uint8_t> kept = read_all(path);
    EXPECT_EQ(std::string(kept.begin(), kept.end()), "replaced");
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) {
        (void)e;
        ++entries;
    }
    EXPECT_EQ(entries, 1);

    expect_error([&] { write_file_atomically(dir.file("no/such/dir/x.png"), a); },
                 {"x.png", "cannot create"});
    fs::create_directory(dir.file("adir"));
    expect_error([&] { write_file_atomically(dir.file("adir"), a); }, {"adir", "cannot replace"});
    expect_error([&] { write_nrrd(Volume{}, dir.file("empty.nrrd"), false); }, {"empty.nrrd"});
}

// ---- phantoms -----------------------------------------------------------------------------

TEST(Phantoms, ConstantCube) {
    const Volume v = make_constant_cube({3, 4, 5}, 0.25f);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{3, 4, 5}));
    EXPECT_EQ(v.sample_count(), 60u);
    for (float x : values_of(v)) EXPECT_EQ(x, 0.25f);
    EXPECT_THROW(make_constant_cube({0, 4, 5}, 1.0f), Error);
    EXPECT_THROW(make_constant_cube({1, 1, 1}, std::nanf("")), Error);
}

TEST(Phantoms, SphericalShellRadii) {
    const uint32_t n = 32;
    const int shells = 4;
    const Volume v = make_spherical_shells(n, shells);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{n, n, n}));
    // Along the x axis through the centre (y, z centres at 16.5 - 16 = 0.5 off the middle,
    // r = hypot(x + 0.5 - 16, 0.5, 0.5)); shell width 4.
    auto expected = [&](uint32_t x, uint32_t y, uint32_t z) {
        const double r = std::hypot(x + 0.5 - 16, y + 0.5 - 16, z + 0.5 - 16);
        const int s = int(r / 4);
        return s < shells ? float(shells - s) / shells : 0.0f;
    };
    EXPECT_EQ(v.at(16, 16, 16), 1.0f);      // core
    EXPECT_EQ(v.at(21, 16, 16), 0.75f);     // r ~ 5.5: shell 1
    EXPECT_EQ(v.at(25, 16, 16), 0.5f);      // r ~ 9.5: shell 2
    EXPECT_EQ(v.at(29, 16, 16), 0.25f);     // r ~ 13.5: shell 3
    EXPECT_EQ(v.at(31, 31, 31), 0.0f);      // corner: outside
    for (uint32_t x = 0; x < n; ++x) EXPECT_EQ(v.at(x, 16, 16), expected(x, 16, 16)) << x;
    const std::vector<float> values = values_of(v);
    std::set<float> distinct(values.begin(), values.end());
    EXPECT_EQ(distinct, (std::set<float>{0.0f, 0.25f, 0.5f, 0.75f, 1.0f}));
    // Symmetric about the centre in every axis.
    for (uint32_t z = 0; z < n; z += 3) {
        for (uint32_t y = 0; y < n; y += 2) {
            for (uint32_t x = 0; x < n; ++x) {
                EXPECT_EQ(v.at(x, y, z), v.at(n - 1 - x, n - 1 - y, n - 1 - z));
            }
        }
    }
    EXPECT_THROW(make_spherical_shells(8, 0), Error);
}

TEST(Phantoms, SheppLogan) {
    const uint32_t n = 64;
    const Volume v = make_shepp_logan_3d(n);
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{n, n, n}));
    EXPECT_EQ(v.type(), VoxelType::F32);
    const ValueRange r = value_range(v);
    EXPECT_EQ(r.min, 0.0f);
    EXPECT_EQ(r.max, 1.0f);
    // Voxel nearest to a point of [-1, 1]^3.
    auto at = [&](double x, double y, double z) {
        auto idx = [&](double u) { return uint32_t(std::lround((u * n + n - 1) / 2)); };
        return v.at(idx(x), idx(y), idx(z));
    };
    EXPECT_EQ(at(0.99, 0.99, 0.99), 0.0f);           // outside the head
    EXPECT_EQ(at(0.0, 0.89, 0.0), 1.0f);             // skull
    EXPECT_NEAR(at(0.0, -0.3, -0.4), 0.2f, 1e-6);    // brain
    EXPECT_NEAR(at(0.22, 0.0, 0.0), 0.0f, 1e-6);     // right ventricle
    EXPECT_NEAR(at(-0.22, 0.0, 0.0), 0.0f, 1e-6);    // left ventricle
    EXPECT_NEAR(at(0.0, 0.35, -0.15), 0.3f, 1e-6);   // the large central ellipsoid
    // The skull (everything >= 0.5) is centred and unrotated: exactly mirror symmetric in x
    // and z. The inner features are not (ventricles of different sizes, unpaired small
    // ellipsoids), so the whole volume is only mostly symmetric.
    std::size_t skull = 0, differ = 0;
    for (uint32_t z = 0; z < n; ++z) {
        for (uint32_t y = 0; y < n; ++y) {
            for (uint32_t x = 0; x < n; ++x) {
                const bool s = v.at(x, y, z) >= 0.5f;
                skull += s;
                EXPECT_EQ(s, v.at(n - 1 - x, y, z) >= 0.5f);
                EXPECT_EQ(s, v.at(x, y, n - 1 - z) >= 0.5f);
                differ += v.at(x, y, z) != v.at(n - 1 - x, y, z);
            }
        }
    }
    EXPECT_GT(skull, v.sample_count() / 100);
    EXPECT_LT(differ, v.sample_count() / 50);
}

// ---- resampling ---------------------------------------------------------------------------

Volume ramp(std::array<uint32_t, 3> dims, VoxelType type = VoxelType::F32) {
    std::vector<float> values;
    for (uint32_t z = 0; z < dims[2]; ++z) {
        for (uint32_t y = 0; y < dims[1]; ++y) {
            for (uint32_t x = 0; x < dims[0]; ++x) values.push_back(float(x + 10 * y + 100 * z));
        }
    }
    Volume v = volume_of(dims, type, values);
    v.spacing = {1, 2, 3};
    v.origin = {10, 20, 30};
    v.source = "ramp";
    return v;
}

// The inline rounding (representable_as, and representable through it) is std::round of the
// clamped value: every half step around every 16-bit value, both clamps, the float just below
// each half, for each integer type.
TEST(Resample, InlineRoundingIsRepresentable) {
    auto check = [](auto tag, VoxelType type) {
        using T = decltype(tag);
        auto want = [](float x) {
            return T(std::round(std::clamp(x, float(std::numeric_limits<T>::min()), float(std::numeric_limits<T>::max()))));
        };
        for (int k = -70000; k <= 70000; ++k) {
            const float f = float(k);  // exact: |k| < 2^24
            for (float x : {f, f + 0.5f, f - 0.5f, std::nextafter(f + 0.5f, -1e9f), std::nextafter(f + 0.5f, 1e9f),
                            f + 0.25f, f - 0.75f}) {
                ASSERT_EQ(representable_as<T>(x), want(x)) << x << " as " << voxel_type_name(type);
                ASSERT_EQ(T(representable(x, type)), want(x)) << x << " as " << voxel_type_name(type);
            }
        }
        for (float x : {1e9f, -1e9f, 0.49999997f, -0.49999997f}) {
            ASSERT_EQ(representable_as<T>(x), want(x)) << x << " as " << voxel_type_name(type);
            ASSERT_EQ(T(representable(x, type)), want(x)) << x << " as " << voxel_type_name(type);
        }
    };
    check(uint8_t{}, VoxelType::U8);
    check(int8_t{}, VoxelType::I8);
    check(uint16_t{}, VoxelType::U16);
    check(int16_t{}, VoxelType::I16);
}

TEST(Resample, Crop) {
    const Volume v = ramp({6, 5, 4});
    const Volume c = crop(v, {1, 2, 3}, {4, 3, 1});
    EXPECT_EQ(c.dims, (std::array<uint32_t, 3>{4, 3, 1}));
    EXPECT_DOUBLE_EQ(c.origin[0], 11);
    EXPECT_DOUBLE_EQ(c.origin[1], 24);
    EXPECT_DOUBLE_EQ(c.origin[2], 39);
    EXPECT_EQ(c.spacing, v.spacing);
    for (uint32_t y = 0; y < 3; ++y) {
        for (uint32_t x = 0; x < 4; ++x) EXPECT_EQ(c.at(x, y, 0), v.at(x + 1, y + 2, 3));
    }
    expect_error([&] { crop(v, {3, 0, 0}, {4, 1, 1}); }, {"ramp", "does not fit"});
    expect_error([&] { crop(v, {0, 0, 0}, {0, 1, 1}); }, {"ramp"});
    expect_error([&] { crop(v, {0xffffffffu, 0, 0}, {2, 1, 1}); }, {"ramp"});
}

TEST(Resample, Downsample2) {
    // 3 x 2 x 1: odd x, and a z axis of 1 that must stay 1 with its spacing.
    Volume v = ramp({3, 2, 1});
    const Volume d = downsample2(v);
    EXPECT_EQ(d.dims, (std::array<uint32_t, 3>{2, 1, 1}));
    EXPECT_DOUBLE_EQ(d.spacing[0], 2);
    EXPECT_DOUBLE_EQ(d.spacing[1], 4);
    EXPECT_DOUBLE_EQ(d.spacing[2], 3);
    EXPECT_EQ(d.origin, v.origin);
    EXPECT_EQ(d.at(0, 0, 0), (0 + 1 + 10 + 11) / 4.0f);
    EXPECT_EQ(d.at(1, 0, 0), (2 + 12) / 2.0f);  // the odd end averages what it has

    const Volume big = ramp({8, 6, 4});
    const Volume e = downsample2(big);
    EXPECT_EQ(e.dims, (std::array<uint32_t, 3>{4, 3, 2}));
    for (uint32_t z = 0; z < 2; ++z) {
        for (uint32_t y = 0; y < 3; ++y) {
            for (uint32_t x = 0; x < 4; ++x) {
                // The mean of a linear ramp over a 2x2x2 box is its value at the box centre.
                EXPECT_NEAR(e.at(x, y, z),
                            (2 * x + 0.5) + 10 * (2 * y + 0.5) + 100 * (2 * z + 0.5), 1e-4);
            }
        }
    }
    // u8 volumes stay u8-exact: 0.5 averages round.
    Volume u;
    u.dims = {2, 1, 1};
    u.samples = std::vector<uint8_t>{1, 2};
    EXPECT_EQ(values_of(downsample2(u)), (std::vector<float>{2}));
}

TEST(Resample, TrilinearIdentityAndLinearRamp) {
    const Volume v = ramp({5, 4, 3});
    const Volume same = resample_trilinear(v, v.dims);
    EXPECT_EQ(values_of(same), values_of(v));
    EXPECT_EQ(same.spacing, v.spacing);

    const Volume up = resample_trilinear(v, {10, 8, 6});
    for (unsigned threads : {1u, 2u, 3u}) {  // rows shared among threads: the same values
        WorkerPool pool(threads);
        EXPECT_TRUE(resample_trilinear(v, {10, 8, 6}, &pool).samples == up.samples) << threads << " threads";
        // And the range of a region, scanned in row chunks by the pool: that of one pass.
        const Region region{{1, 2, 0}, {9, 6, 6}};
        const ValueRange one = region_range(up, region), shared = region_range(up, region, &pool);
        EXPECT_EQ(shared.min, one.min);
        EXPECT_EQ(shared.max, one.max);
        float lo = 1e30f, hi = -1e30f;
        for (uint32_t z = 0; z < 6; ++z)
            for (uint32_t y = 2; y < 8; ++y)
                for (uint32_t x = 1; x < 10; ++x) lo = std::min(lo, up.at(x, y, z)), hi = std::max(hi, up.at(x, y, z));
        EXPECT_EQ(one.min, lo);
        EXPECT_EQ(one.max, hi);
    }
    EXPECT_DOUBLE_EQ(up.spacing[0], 0.5);
    EXPECT_DOUBLE_EQ(up.spacing[1], 1.0);
    EXPECT_DOUBLE_EQ(up.spacing[2], 1.5);
    EXPECT_EQ(up.origin, v.origin);
    for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(up.dims[a] * up.spacing[a], v.dims[a] * v.spacing[a]);  // extent kept
    }
    // Output voxel i samples input position (i + 0.5) / 2 - 0.5, clamped to [0, n - 1]; a
    // linear ramp is reproduced exactly there.
    auto pos = [](uint32_t i, uint32_t n) {
        return std::clamp((i + 0.5) / 2 - 0.5, 0.0, double(n - 1));
    };
    for (uint32_t z = 0; z < 6; ++z) {
        for (uint32_t y = 0; y < 8; ++y) {
            for (uint32_t x = 0; x < 10; ++x) {
                const double want = pos(x, 5) + 10 * pos(y, 4) + 100 * pos(z, 3);
                EXPECT_NEAR(up.at(x, y, z), want, 1e-4) << x << "," << y << "," << z;
            }
        }
    }
    const Volume down = resample_trilinear(v, {1, 1, 1});
    EXPECT_NEAR(down.at(0, 0, 0), 2 + 10 * 1.5 + 100 * 1, 1e-4);  // the centre
    EXPECT_THROW(resample_trilinear(v, {0, 1, 1}), Error);
}

TEST(Resample, ConvertType) {
    Volume v;
    v.dims = {6, 1, 1};
    v.samples = std::vector<float>{-5.0f, 0.4f, 0.5f, 254.6f, 300.0f, -32769.0f};
    const Volume u8 = convert_type(v, VoxelType::U8);
    EXPECT_EQ(u8.type(), VoxelType::U8);
    EXPECT_EQ(values_of(u8), (std::vector<float>{0, 0, 1, 255, 255, 0}));
    const Volume i16 = convert_type(v, VoxelType::I16);
    EXPECT_EQ(values_of(i16), (std::vector<float>{-5, 0, 1, 255, 300, -32768}));
    const Volume u16 = convert_type(v, VoxelType::U16);
    EXPECT_EQ(values_of(u16), (std::vector<float>{0, 0, 1, 255, 300, 0}));
    EXPECT_EQ(values_of(convert_type(v, VoxelType::F32)), values_of(v));
    // A rescaled volume converts its values, and the copy has no rescale.
    Volume r = volume_of({3, 1, 1}, VoxelType::U8, std::vector<float>{0, 10, 255});
    r.rescale = {-2, 100};
    const Volume ri = convert_type(r, VoxelType::I16);
    EXPECT_EQ(values_of(ri), (std::vector<float>{100, 80, -410}));
    EXPECT_TRUE(ri.rescale.identity());
}

// ---- info ---------------------------------------------------------------------------------

TEST(VolumeInfo, HistogramAndDescription) {
    // u16 samples 1000, 500, 499 with a rescale of 0.1: values 100, 50 and 49.9 (as float), read
    // through the transform.
    Volume v;
    v.dims = {2, 3, 4};
    v.spacing = {0.5, 0.5, 2};
    v.source = "tiny.nrrd";
    std::vector<uint16_t> stored(24, 0);
    stored[0] = 1000, stored[1] = 500, stored[2] = 499;
    v.samples = stored;
    v.rescale = {0.1, 0};
    EXPECT_EQ(v.value(2), 49.9f);
    EXPECT_EQ(histogram(v, 2, {0, 100}), (std::vector<uint64_t>{22, 2}));
    EXPECT_EQ(histogram(v, 4, {40, 60}), (std::vector<uint64_t>{0, 1, 1, 0}));  // others out
    EXPECT_EQ(histogram(v, 1, {0, 0}), (std::vector<uint64_t>{21}));
    EXPECT_THROW(histogram(v, 0, {0, 1}), Error);
    EXPECT_THROW(histogram(v, 3, {1, 0}), Error);

    const std::string text = describe_volume(v, 4);
    for (const char* part : {"file:          tiny.nrrd", "dims:          2 x 3 x 4 (24 voxels)",
                             "type:          u16 (48 bytes held)", "rescale:       value = 0.1 x stored + 0",
                             "spacing:       0.5 x 0.5 x 2",
                             "physical size: 1 x 1.5 x 8",
                             "patient frame: none in the header", "value range:   0 .. 100",
                             "mean:          8.32917", "at minimum:    87.5% of voxels",
                             "histogram (4 bins over 0 .. 100):"}) {
        EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
    }
    // 4 bins: 21 zeros, 49.9 in bin 1, 50 in bin 2, 100 in bin 3.
    EXPECT_NE(text.find(std::string(40, '#')), std::string::npos) << text;
    std::size_t lines = 0;
    for (char c : text) lines += c == '\n';
    EXPECT_EQ(lines, 12u + 4u);
}

}  // namespace

// Hostile input for every parser: headers that claim far more than the file holds, values
// outside the types they are converted to, and the committed fuzz regression inputs
// (fuzz/regressions/<target>/), replayed here so the ordinary build checks them too. Every
// rejection must be a one-line voltex::Error; nothing may crash or allocate what a header claims.
// And nothing lost: a failed write leaves the previous file as it was.
#include <gtest/gtest.h>

#include "test_support.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "classify/transfer_function.h"
#include "codec/ktx2.h"
#include "scene/scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "volume/dicom_slice.h"
#include "volume/nifti_reader.h"
#include "volume/nrrd_reader.h"
#include "volume/raw_reader.h"
#include "volume/tiff_stack_reader.h"

namespace fs = std::filesystem;
using namespace voltex;

using voltex::test::expect_error;
using voltex::test::TempDir;

namespace {


std::vector<uint8_t> read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void write_text(const std::string& path, const std::string& text) {
    write_all(path, std::vector<uint8_t>(text.begin(), text.end()));
}


void put16(std::vector<uint8_t>& b, std::size_t at, int v) {
    b[at] = uint8_t(v & 0xFF);
    b[at + 1] = uint8_t((v >> 8) & 0xFF);
}
void put32(std::vector<uint8_t>& b, std::size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = uint8_t(v >> (8 * i));
}

}  // namespace

// ---- sizes claimed by headers ------------------------------------------------------------------

TEST(Hostile, NrrdClaiming2To60VoxelsIsRefusedBeforeAllocating) {
    TempDir dir;
    write_text(dir.file("big.nrrd"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1048576 1048576 1048576\n"
                                     "encoding: raw\n\nxyz");
    expect_error([&] { read_nrrd(dir.file("big.nrrd")); }, {"big.nrrd", "claim more than"});
    // Within the limit, but the file holds 3 bytes of the 1 GiB the header promises.
    write_text(dir.file("short.nrrd"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1024 1024 1024\n"
                                       "encoding: raw\n\nxyz");
    expect_error([&] { read_nrrd(dir.file("short.nrrd")); }, {"short.nrrd", "truncated"});
}

TEST(Hostile, NiftiClaimingHugeDimsIsRefused) {
    TempDir dir;
    std::vector<uint8_t> h(352, 0);
    put32(h, 0, 348);
    put16(h, 40, 3);
    put16(h, 42, 32767), put16(h, 44, 32767), put16(h, 46, 32767);
    put16(h, 70, 16);  // float32
    put32(h, 108, 0x43B00000);  // vox_offset 352.0f
    h[344] = 'n', h[345] = '+', h[346] = '1';
    write_all(dir.file("huge.nii"), h);
    expect_error([&] { read_nifti(dir.file("huge.nii")); }, {"huge.nii", "claim more than"});
    put16(h, 42, 1000), put16(h, 44, 1000), put16(h, 46, 500);  // 2 GB of float, file 352 B
    write_all(dir.file("liar.nii"), h);
    expect_error([&] { read_nifti(dir.file("liar.nii")); }, {"liar.nii", "truncated"});
}

TEST(Hostile, RawDimsThatOverflowAreRefused) {
    TempDir dir;
    write_text(dir.file("x.raw"), "abcd");
    RawOptions o;
    o.dims = {int64_t(1) << 40, int64_t(1) << 40, 4};
    expect_error([&] { read_raw(dir.file("x.raw"), o); }, {"x.raw", "claim more than"});
    o.dims = {1 << 20, 1 << 10, 1};
    o.type = VoxelType::F32;
    expect_error([&] { read_raw(dir.file("x.raw"), o); }, {"x.raw", "truncated"});
}

TEST(Hostile, Ktx2ClaimingHugeDimsIsRefused) {
    TempDir dir;
    EncodedTexture t;
    t.encoding = Encoding::Rgba8;
    t.dims = {4, 4, 1};
    t.bytes.assign(64, 7);
    write_ktx2(t, dir.file("t.ktx2"));
    std::vector<uint8_t> f = read_all(dir.file("t.ktx2"));
    put32(f, 20, 65536), put32(f, 24, 65536), put32(f, 28, 65536);  // pixelWidth/Height/Depth
    write_all(dir.file("huge.ktx2"), f);
    expect_error([&] { read_ktx2(dir.file("huge.ktx2")); }, {"huge.ktx2"});
    std::vector<uint8_t> cut(f.begin(), f.begin() + 60);
    write_all(dir.file("cut.ktx2"), cut);
    expect_error([&] { read_ktx2(dir.file("cut.ktx2")); }, {"cut.ktx2"});
}

TEST(Hostile, TiffClaimingHugePagesIsRefused) {
    // A little-endian TIFF whose one page claims 40000 x 40000 16-bit pixels (3.2 GB, within the
    // voxel limit) in one strip of 8 bytes: refused by the 1000:1 decode limit before anything
    // is allocated.
    std::vector<uint8_t> t = {'I', 'I', 42, 0, 8, 0, 0, 0};
    auto entry = [&](uint16_t tag, uint16_t type, uint32_t count, uint32_t value) {
        const uint8_t e[12] = {uint8_t(tag), uint8_t(tag >> 8), uint8_t(type), uint8_t(type >> 8),
                               uint8_t(count), uint8_t(count >> 8), uint8_t(count >> 16), uint8_t(count >> 24),
                               uint8_t(value), uint8_t(value >> 8), uint8_t(value >> 16), uint8_t(value >> 24)};
        t.insert(t.end(), e, e + 12);
    };
    t.push_back(8), t.push_back(0);  // 8 entries
    entry(256, 4, 1, 40000);         // ImageWidth
    entry(257, 4, 1, 40000);         // ImageLength
    entry(258, 3, 1, 16);            // BitsPerSample
    entry(259, 3, 1, 1);             // no compression
    entry(262, 3, 1, 1);             // min-is-black
    entry(273, 4, 1, 200);           // StripOffsets
    entry(278, 4, 1, 40000);         // RowsPerStrip
    entry(279, 4, 1, 8);             // StripByteCounts
    t.insert(t.end(), 4, 0);         // no next page
    t.resize(208, 0);
    expect_error([&] { read_tiff_pages(t, "huge.tif"); }, {"huge.tif", "1000:1"});
}

// ---- values outside the types they become (found by review; fuzz regressions kept) ---------

TEST(Hostile, SceneNumbersOutsideTheirTypesAreErrors) {
    const std::string v = R"({"volumes":[{"path":"a.raw","raw":)";
    expect_error([&] { parse_scene(v + R"({"dims":[1e30,1,1],"type":"u8"}}]})", "s.json", ""); },
                 {"s.json", "raw.dims", "whole number"});
    expect_error([&] { parse_scene(v + R"({"dims":[1,1,1],"type":"u8","offset":-1}}]})", "s.json", ""); },
                 {"s.json", "raw.offset"});
    expect_error([&] { parse_scene(R"({"volumes":[{"path":"a.nrrd"}],"render":{"budget":-5}})", "s.json", ""); },
                 {"s.json", "render.budget"});
    expect_error([&] { parse_scene(R"({"volumes":[{"path":"a.nrrd","x":-1888888888888888E88888888888888}]})", "s.json", ""); },
                 {"s.json", "not valid JSON"});
    // "spacing" alone is how a TIFF stack gets its voxel size.
    const Scene s = parse_scene(R"({"volumes":[{"path":"stack","series":2,"raw":{"spacing":[1,1,3]}}]})", "s.json", "");
    EXPECT_EQ(s.volumes[0].series, "2");
    EXPECT_EQ(s.volumes[0].raw->spacing[2], 3.0);
}

TEST(Hostile, TransferFunctionTypesAndRanges) {
    expect_error([] { parse_transfer_function(R"({"space":[1],"color":[[0,0,0,0]],"opacity":[[0,0]]})", "t.json"); },
                 {"t.json", "'space'"});
    expect_error([] { parse_transfer_function(R"({"color":[[-1e300,0,0,0],[1e300,1,1,1]],"opacity":[[0,0.5]]})", "t.json"); },
                 {"t.json", "float range"});
    expect_error([] { parse_transfer_function("[1e99999]", "t.json"); }, {"t.json", "not valid JSON"});
}

// ---- the fuzz regression inputs -------------------------------------------------------------

TEST(Hostile, FuzzRegressionInputsAreClearErrors) {
    const fs::path root = fs::path(VOLTEX_SOURCE_DIR) / "fuzz" / "regressions";
    ASSERT_TRUE(fs::is_directory(root)) << root;
    int replayed = 0;
    for (const auto& target : fs::directory_iterator(root)) {
        const std::string name = target.path().filename().string();
        for (const auto& input : fs::directory_iterator(target.path())) {
            SCOPED_TRACE(input.path().string());
            const std::string path = input.path().string();
            const std::vector<uint8_t> bytes = read_all(path);
            const std::string text(bytes.begin(), bytes.end());
            try {
                if (name == "nrrd") read_nrrd(path);
                else if (name == "nifti") read_nifti(path);
                else if (name == "dicom") read_dicom_slice(bytes, path, true);
                else if (name == "tiff") read_tiff_pages(bytes, path);
                else if (name == "ktx2") read_ktx2(path);
                else if (name == "scene") parse_scene(text, path, "/nonexistent");
                else if (name == "tf") parse_transfer_function(text, path);
                else FAIL() << "no replay for fuzz target '" << name << "': add one here";
            } catch (const Error& e) {
                EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
            }
            ++replayed;
        }
    }
    EXPECT_GT(replayed, 0);
}

// ---- nothing lost -----------------------------------------------------------------------------

TEST(Hostile, FailedAtomicWriteKeepsTheOldFileAndLeavesNoTemporary) {
    TempDir dir;
    const std::string target = dir.file("out.png");
    write_text(target, "the previous image");
    expect_error([&] {
        write_file_atomically(target, [](std::ostream& out) {
            out << "half of a new ima";
            throw Error("encoder failed midway");
        });
    }, {"encoder failed midway"});
    const std::vector<uint8_t> kept = read_all(target);
    EXPECT_EQ(std::string(kept.begin(), kept.end()), "the previous image");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);

    // A folder that does not exist: an error naming the target, nothing created.
    expect_error([&] { write_file_atomically(dir.file("no/such/dir/x.csv"), std::vector<uint8_t>{1}); },
                 {"no/such/dir/x.csv"});
}

TEST(Hostile, CliWithBrokenSceneLeavesExistingOutputIntact) {
    TempDir dir;
    const std::string out = dir.file("existing.png");
    write_text(out, "an earlier render");
    write_text(dir.file("broken.json"), R"({"volumes": [{"path": "x.nrrd"}], "camera": {"zoom": )");
    const std::string cmd = std::string(VOLTEX_CLI) + " render " + dir.file("broken.json") + " -o " + out +
                            " > " + dir.file("log.txt") + " 2>&1";
    EXPECT_NE(std::system(cmd.c_str()), 0);
    const std::vector<uint8_t> kept = read_all(out);
    EXPECT_EQ(std::string(kept.begin(), kept.end()), "an earlier render");
    for (const auto& e : fs::directory_iterator(dir.path)) {
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    }
}

// DICOM series: small series written with GDCM from the real CThead voxels, read back and
// compared voxel for voxel; every way a series can be inconsistent; hostile single files.
#include <gdcmAttribute.h>
#include <gdcmDataSet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "slice_writers.h"
#include "test_support.h"
#include "util/error.h"
#include "volume/dicom_reader.h"
#include "volume/dicom_slice.h"
#include "volume/dicom_structure.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

namespace fs = std::filesystem;
using namespace voltex;
using voltex::test::DicomSliceSpec;
using voltex::test::write_dicom_slice;

using voltex::test::expect_error;
using voltex::test::TempDir;

namespace {


// 64x64x16 of the head around the orbits: bone, soft tissue and air in one block.
constexpr std::array<uint32_t, 3> kBegin{96, 80, 48};
constexpr std::array<uint32_t, 3> kSize{64, 64, 16};
const Volume& source_crop() {
    static const Volume v = crop(test::shared_cthead(), kBegin, kSize);
    return v;
}

std::vector<int32_t> slice_values(const Volume& v, uint32_t z, double scale = 1, double offset = 0) {
    std::vector<int32_t> out(std::size_t(v.dims[0]) * v.dims[1]);
    for (uint32_t y = 0; y < v.dims[1]; ++y)
        for (uint32_t x = 0; x < v.dims[0]; ++x)
            out[std::size_t(y) * v.dims[0] + x] = int32_t(std::lround(v.at(x, y, z) * scale + offset));
    return out;
}

DicomSliceSpec slice_spec(const Volume& v, uint32_t z) {
    DicomSliceSpec s;
    s.columns = v.dims[0];
    s.rows = v.dims[1];
    s.stored = slice_values(v, z);
    s.pixel_spacing = {0.5, 0.5};
    s.position = {-16.0, -16.0, 10.0 + 2.0 * z};
    s.instance_number = int(z) + 1;
    return s;
}

// Writes `v` as a series in `dir`, slice z to file names[z], through `tweak` per slice.
void write_series(const Volume& v, const TempDir& dir, const std::vector<std::string>& names,
                  const std::function<void(uint32_t, DicomSliceSpec&)>& tweak = {}) {
    for (uint32_t z = 0; z < v.dims[2]; ++z) {
        DicomSliceSpec s = slice_spec(v, z);
        if (tweak) tweak(z, s);
        write_dicom_slice(dir.file(names[z]), s);
    }
}

// prefix + n. Appended rather than "prefix" + std::to_string(n): GCC 12 at -O3 warns about
// the latter (-Wrestrict, GCC bug 105329).
std::string numbered(const std::string& prefix, std::size_t n, const std::string& suffix = "") {
    std::string s = prefix;
    s += std::to_string(n);
    s += suffix;
    return s;
}

std::vector<std::string> plain_names(std::size_t n, const std::string& prefix = "IM") {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < n; ++i) names.push_back(numbered(prefix, i + 1000));
    return names;
}

void expect_same_voxels(const Volume& got, const Volume& want, double scale = 1, double offset = 0) {
    ASSERT_EQ(got.dims, want.dims);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < want.sample_count(); ++i) {
        if (got.value(i) != float(want.value(i) * scale + offset) && bad++ < 5) {
            ADD_FAILURE() << "voxel " << i << ": " << got.value(i) << " != " << want.value(i) * scale + offset;
        }
    }
    EXPECT_EQ(bad, 0u);
}


ReadOptions quiet(std::vector<std::string>* warnings = nullptr, const std::string& series = "") {
    ReadOptions o;
    o.series = series;
    o.warn = [warnings](const std::string& w) {
        if (warnings) warnings->push_back(w);
    };
    return o;
}

std::vector<uint8_t> file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}


#define REQUIRE_CTHEAD() VOLTEX_REQUIRE_FILE(test::shared_data("CThead_256x256x113_int16be.raw.gz"))

}  // namespace

// Files named in an order unrelated to position, instance numbers shuffled too: the reader
// must order by ImagePositionPatient along the normal.
TEST(Dicom, ShuffledFilesAreOrderedByPosition) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    std::vector<uint32_t> perm(src.dims[2]);
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
    std::vector<std::string> names(src.dims[2]);
    for (uint32_t z = 0; z < src.dims[2]; ++z) names[z] = numbered("slice", perm[z], ".dcm");
    write_series(src, dir, names, [&](uint32_t z, DicomSliceSpec& s) { s.instance_number = int(perm[z]) + 1; });

    std::vector<std::string> warnings;
    const Volume v = read_volume(dir.str(), quiet(&warnings));
    expect_same_voxels(v, src);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    EXPECT_NEAR(v.spacing[0], 0.5, 1e-9);
    EXPECT_NEAR(v.spacing[1], 0.5, 1e-9);
    EXPECT_NEAR(v.spacing[2], 2.0, 1e-9);
    EXPECT_NEAR(v.origin[0], -16.25, 1e-9);  // first pixel centre minus half a pixel
    EXPECT_NEAR(v.origin[2], 9.0, 1e-9);
    EXPECT_EQ(v.type(), VoxelType::I16);

    // One file of the series stands for the whole series.
    const Volume w = read_volume(dir.file(names[5]), quiet());
    expect_same_voxels(w, src);
}

// Coronal slices whose positions decrease along z: the order is along r x c, not along z.
TEST(Dicom, OrdersAlongTheSliceNormal) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    write_series(src, dir, plain_names(src.dims[2]), [](uint32_t z, DicomSliceSpec& s) {
        s.orientation = {1, 0, 0, 0, 0, -1};  // normal (0, 1, 0)
        s.position = {0.0, 3.0 * z - 20.0, 100.0};  // constant z: ordering by z would fail
    });
    const Volume v = read_volume(dir.str(), quiet());
    expect_same_voxels(v, src);
    EXPECT_NEAR(v.spacing[2], 3.0, 1e-9);
    // The patient frame: columns along the row direction, the column direction and the normal,
    // scaled by the spacings, from the first slice's position.
    ASSERT_TRUE(v.index_to_patient);
    const glm::dmat4& m = *v.index_to_patient;
    const glm::dvec3 r(1, 0, 0), c(0, 0, -1), n(0, 1, 0), p0(0, -20, 100);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(m[0][k], r[k] * v.spacing[0], 1e-9);
        EXPECT_NEAR(m[1][k], c[k] * v.spacing[1], 1e-9);
        EXPECT_NEAR(m[2][k], n[k] * 3.0, 1e-9);
        EXPECT_NEAR(m[3][k], p0[k], 1e-9);
    }
}

TEST(Dicom, SignedDataWithRescaleGivesHounsfieldUnits) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    // Signed stored values (CThead - 1024 spans -1024..2248) with intercept -1000: read value =
    // stored - 1000.
    write_series(src, dir, plain_names(src.dims[2]), [&](uint32_t z, DicomSliceSpec& s) {
        s.stored = slice_values(src, z, 1, -1024);
        s.is_signed = true;
        s.intercept = -1000;
    });
    const Volume v = read_volume(dir.str(), quiet());
    expect_same_voxels(v, src, 1, -2024);
    EXPECT_EQ(v.type(), VoxelType::I16);
    EXPECT_EQ(v.rescale.intercept, -1000);
    const std::vector<float> values = values_of(v);
    float lo = *std::min_element(values.begin(), values.end());
    EXPECT_LT(lo, -1000.0f);  // air in Hounsfield units
}

TEST(Dicom, UnsignedDataWithFractionalSlope) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    write_series(src, dir, plain_names(src.dims[2]), [&](uint32_t, DicomSliceSpec& s) {
        s.is_signed = false;
        s.slope = 0.5;
        s.intercept = -10;
    });
    const Volume v = read_volume(dir.str(), quiet());
    expect_same_voxels(v, src, 0.5, -10);
    // The stored u16 samples, the rescale kept beside them as a transform (no float copy).
    EXPECT_EQ(v.type(), VoxelType::U16);
    EXPECT_EQ(v.rescale.slope, 0.5);
    EXPECT_EQ(v.rescale.intercept, -10);
}

TEST(Dicom, EightBitUnsigned) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    write_series(src, dir, plain_names(src.dims[2]), [&](uint32_t z, DicomSliceSpec& s) {
        s.stored = slice_values(src, z, 1.0 / 16);
        s.bits_allocated = s.bits_stored = 8;
        s.is_signed = false;
    });
    const Volume v = read_volume(dir.str(), quiet());
    ASSERT_EQ(v.dims, src.dims);
    EXPECT_EQ(v.type(), VoxelType::U8);
    for (std::size_t i = 0; i < v.sample_count(); i += 97) {
        ASSERT_EQ(v.value(i), float(std::lround(src.value(i) / 16.0)));
    }
}

// 12 bits stored in 16 with garbage above bit 11: the garbage is masked, signed values are
// sign-extended from bit 11.
TEST(Dicom, BitsStoredMasksHighBits) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    TempDir dir;
    const Volume two = crop(src, {0, 0, 0}, {64, 64, 2});
    write_series(two, dir, plain_names(2), [&](uint32_t z, DicomSliceSpec& s) {
        s.bits_stored = 12;
        s.is_signed = true;
        s.stored = slice_values(src, z, 1, -1024);  // -1024..2248 fits in 12-bit signed
        for (int32_t& v : s.stored) v = (v & 0x0FFF) | 0x5000;  // overlay bits set
    });
    const Volume v = read_volume(dir.str(), quiet());
    expect_same_voxels(v, two, 1, -1024);
}

// The encodings GDCM writes: implicit VR, explicit big endian, and the lossless compressions
// RLE, JPEG, JPEG-LS and JPEG 2000 (each through voltex's codestream checks).
TEST(Dicom, TransferSyntaxes) {
    REQUIRE_CTHEAD();
    const Volume four = crop(source_crop(), {0, 0, 0}, {64, 64, 4});
    for (const char* ts : {"1.2.840.10008.1.2", "1.2.840.10008.1.2.2", "1.2.840.10008.1.2.5",
                           "1.2.840.10008.1.2.4.70", "1.2.840.10008.1.2.4.80", "1.2.840.10008.1.2.4.90"}) {
        SCOPED_TRACE(ts);
        TempDir dir;
        write_series(four, dir, plain_names(4), [&](uint32_t, DicomSliceSpec& s) { s.transfer_syntax = ts; });
        const DicomSlice header = read_dicom_slice(file_bytes(dir.file("IM1000")), "IM1000", false);
        EXPECT_EQ(header.transfer_syntax, ts);
        const Volume v = read_volume(dir.str(), quiet());
        expect_same_voxels(v, four);
    }
}

// A tilted gantry shifts each slice within its plane; the reader moves the slices back onto
// a rectangular grid and says so. Slice k is written shifted by k rows (0.5 mm per 2 mm step:
// 14.04 degrees), so after correction voxel (x, y, z) is the source voxel wherever y >= z.
TEST(Dicom, GantryTiltIsResampledWithAWarning) {
    REQUIRE_CTHEAD();
    const Volume big = crop(test::shared_cthead(), kBegin, {64, 64 + 16, 16});
    TempDir dir;
    for (uint32_t z = 0; z < 16; ++z) {
        DicomSliceSpec s = slice_spec(source_crop(), z);
        for (uint32_t y = 0; y < 64; ++y)
            for (uint32_t x = 0; x < 64; ++x) s.stored[y * 64 + x] = int32_t(big.at(x, y + z, z));
        s.position = {-16.0, -16.0 + 0.5 * z, 10.0 + 2.0 * z};
        write_dicom_slice(dir.file(numbered("t", z)), s);
    }
    std::vector<std::string> warnings;
    const Volume v = read_volume(dir.str(), quiet(&warnings));
    ASSERT_EQ(warnings.size(), 1u) << warnings[0] << " | " << warnings[1];
    EXPECT_NE(warnings[0].find("gantry tilt of 14"), std::string::npos) << warnings[0];
    ASSERT_EQ(v.dims, (std::array<uint32_t, 3>{64, 64, 16}));
    EXPECT_NEAR(v.spacing[2], 2.0, 1e-9);
    const Volume& src = source_crop();
    for (uint32_t z = 0; z < 16; ++z)
        for (uint32_t y = z; y < 64; ++y)
            for (uint32_t x = 0; x < 64; ++x) ASSERT_EQ(v.at(x, y, z), src.at(x, y, z)) << x << "," << y << "," << z;
}

TEST(Dicom, UnevenGapIsAnErrorNamingBothSlices) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(source_crop(), dir, plain_names(16), [](uint32_t z, DicomSliceSpec& s) {
        if (z >= 9) s.position[2] += 0.5;  // the gap between slices 8 and 9 is 2.5 mm
    });
    expect_error([&] { read_volume(dir.str(), quiet()); },
                 {dir.str(), "uneven slice gaps", "IM1008", "IM1009", "2.5 mm", "1 %"});
}

TEST(Dicom, MissingSliceIsAnErrorNamingItsNeighbours) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(source_crop(), dir, plain_names(16));
    fs::remove(dir.file("IM1006"));
    expect_error([&] { read_volume(dir.str(), quiet()); },
                 {"slice missing", "IM1005", "IM1007", "4 mm", "1 slice(s) missing"});
}

TEST(Dicom, MixedOrientationIsAnError) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(source_crop(), dir, plain_names(16), [](uint32_t z, DicomSliceSpec& s) {
        if (z == 3) s.orientation = {1, 0, 0, 0, 0.995, 0.0998749};
    });
    expect_error([&] { read_volume(dir.str(), quiet()); },
                 {"IM1003", "ImageOrientationPatient (0020,0037)", "IM1000", "mix orientations"});
}

TEST(Dicom, InconsistentRowsAndColumnsIsAnError) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(source_crop(), dir, plain_names(16), [](uint32_t z, DicomSliceSpec& s) {
        if (z == 4) {
            s.columns = 32;
            s.stored.resize(32 * 64);
        }
    });
    expect_error([&] { read_volume(dir.str(), quiet()); }, {"IM1004", "Columns x Rows", "32x64", "64x64"});
}

TEST(Dicom, TwoSlicesAtOnePositionIsAnError) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(source_crop(), dir, plain_names(16), [](uint32_t z, DicomSliceSpec& s) {
        if (z == 7) s.position[2] -= 2.0;
    });
    expect_error([&] { read_volume(dir.str(), quiet()); }, {"same position", "IM1006", "IM1007"});
}

TEST(Dicom, SeveralSeriesInOneFolderAreListedAndChosen) {
    REQUIRE_CTHEAD();
    const Volume& src = source_crop();
    const Volume small = crop(src, {0, 0, 0}, {32, 32, 4});
    TempDir dir;
    write_series(src, dir, plain_names(16, "A"));
    write_series(small, dir, plain_names(4, "B"), [](uint32_t, DicomSliceSpec& s) {
        s.series_uid = "1.2.826.0.1.3680043.2.1125.2";
        s.series_description = "bone window";
        s.series_number = 2;
    });
    expect_error([&] { read_volume(dir.str(), quiet()); },
                 {"2 DICOM series", "--series", "[1] 1.2.826.0.1.3680043.2.1125.1 'test series' CT, 16 slices of 64x64",
                  "[2] 1.2.826.0.1.3680043.2.1125.2 'bone window' CT, 4 slices of 32x32"});
    expect_same_voxels(read_volume(dir.str(), quiet(nullptr, "1.2.826.0.1.3680043.2.1125.1")), src);
    expect_same_voxels(read_volume(dir.str(), quiet(nullptr, "2")), small);
    expect_same_voxels(read_volume(dir.file("B1001"), quiet()), small);  // the file's series
    expect_error([&] { read_volume(dir.str(), quiet(nullptr, "3")); }, {"--series 3", "no such series", "[2]"});

    const auto listed = list_dicom_series(dir.str());
    ASSERT_EQ(listed.size(), 2u);
    EXPECT_EQ(listed[1].slices, 4u);
    EXPECT_EQ(listed[1].description, "bone window");
}

TEST(Dicom, UnsupportedPixelFormatsNameTheField) {
    TempDir dir;
    DicomSliceSpec s;
    s.columns = s.rows = 4;
    s.stored.assign(16, 7);
    s.bits_allocated = s.bits_stored = 32;
    s.is_signed = false;
    write_dicom_slice(dir.file("a32"), s);
    expect_error([&] { read_volume(dir.file("a32"), quiet()); }, {"a32", "BitsAllocated (0028,0100)", "32"});

    DicomSliceSpec rgb;
    rgb.columns = rgb.rows = 4;
    rgb.samples = 3;
    rgb.bits_allocated = rgb.bits_stored = 8;
    rgb.is_signed = false;
    rgb.stored.assign(48, 9);
    write_dicom_slice(dir.file("rgb"), rgb);
    expect_error([&] { read_dicom_slice(file_bytes(dir.file("rgb")), "rgb", true); },
                 {"rgb", "SamplesPerPixel (0028,0002)", "3"});

    DicomSliceSpec multi = s;
    multi.bits_allocated = multi.bits_stored = 16;
    multi.edit = [](gdcm::DataSet& ds) {
        gdcm::Attribute<0x0028, 0x0008> frames{3};
        ds.Replace(frames.GetAsDataElement());
    };
    write_dicom_slice(dir.file("multi"), multi);
    expect_error([&] { read_dicom_slice(file_bytes(dir.file("multi")), "multi", true); },
                 {"NumberOfFrames (0028,0008)", "3"});
}

// Hand-damaged files: every one a one-line error, never a crash or a huge allocation.
TEST(Dicom, HostileFilesAreClearErrors) {
    TempDir dir;
    DicomSliceSpec s;
    s.columns = s.rows = 8;
    s.stored.assign(64, 100);
    write_dicom_slice(dir.file("good"), s);
    const std::vector<uint8_t> good = file_bytes(dir.file("good"));
    ASSERT_NO_THROW(read_dicom_slice(good, "good", true));

    // Cut anywhere: the structure walk or the pixel length check names the problem.
    for (std::size_t cut : {std::size_t(100), std::size_t(140), good.size() / 2, good.size() - 1}) {
        std::vector<uint8_t> bytes(good.begin(), good.begin() + std::ptrdiff_t(cut));
        EXPECT_THROW(read_dicom_slice(bytes, "cut", true), Error) << cut;
    }
    // The pixel data element claims 4 GiB.
    std::vector<uint8_t> huge = good;
    const std::size_t pixel = huge.size() - 128 - 4;  // 128 bytes of pixels, then its length
    ASSERT_EQ(huge[pixel - 8], 0xE0);                // (7FE0,0010) OW
    huge[pixel] = huge[pixel + 1] = huge[pixel + 2] = 0xFF;
    huge[pixel + 3] = 0xFE;
    expect_error([&] { read_dicom_slice(huge, "huge", true); }, {"huge", "(7FE0,0010) claims 4278190079 bytes"});

    // Rows x Columns larger than the pixel data.
    DicomSliceSpec liar = s;
    liar.edit = [](gdcm::DataSet& ds) {
        gdcm::Attribute<0x0028, 0x0010> rows{60000};
        ds.Replace(rows.GetAsDataElement());
    };
    write_dicom_slice(dir.file("liar"), liar);
    expect_error([&] { read_dicom_slice(file_bytes(dir.file("liar")), "liar", true); },
                 {"liar", "PixelData (7FE0,0010) holds 128 bytes", "need 960000"});
    // The header pass says so too, before a series reader sizes a volume from Rows x Columns.
    expect_error([&] { read_dicom_slice(file_bytes(dir.file("liar")), "liar", false); },
                 {"liar", "PixelData (7FE0,0010) holds 128 bytes"});

    // Only the preamble and magic: no transfer syntax.
    const std::vector<uint8_t> bare(good.begin(), good.begin() + 132);
    expect_error([&] { read_dicom_slice(bare, "bare", true); }, {"bare", "TransferSyntaxUID (0002,0010) is missing"});

    expect_error([&] { read_dicom_slice(std::vector<uint8_t>(200, 0), "zeros", true); }, {"zeros", "DICM"});
    EXPECT_FALSE(has_dicom_magic(std::vector<uint8_t>(131, 0)));
}

TEST(Dicom, DeepNestingIsRefused) {
    // Preamble, DICM, a meta group with the transfer syntax, then 40 nested undefined-length
    // sequences: the walk stops at 16 levels.
    std::vector<uint8_t> f(128, 0);
    for (char c : std::string("DICM")) f.push_back(uint8_t(c));
    const std::string ts = "1.2.840.10008.1.2.1";
    const uint8_t meta[] = {0x02, 0x00, 0x10, 0x00, 'U', 'I', uint8_t(ts.size() + 1), 0x00};
    f.insert(f.end(), meta, meta + 8);
    f.insert(f.end(), ts.begin(), ts.end());
    f.push_back(0);
    for (int i = 0; i < 40; ++i) {
        const uint8_t sq[] = {0x08, 0x00, 0x15, 0x11, 'S', 'Q', 0, 0, 0xFF, 0xFF, 0xFF, 0xFF,
                              0xFE, 0xFF, 0x00, 0xE0, 0xFF, 0xFF, 0xFF, 0xFF};
        f.insert(f.end(), sq, sq + sizeof sq);
    }
    expect_error([&] { check_dicom_structure(f, "deep"); }, {"deep", "nested deeper than 16"});
}

TEST(Dicom, FolderAndDispatchErrors) {
    TempDir dir;
    expect_error([&] { read_volume(dir.str(), quiet()); }, {dir.str(), "no DICOM (Part 10) or TIFF files"});
    DicomSliceSpec s;
    s.columns = s.rows = 4;
    s.stored.assign(16, 1);
    write_dicom_slice(dir.file("one"), s);
    const Volume v = read_volume(dir.file("one"), quiet());  // no extension: found by content
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{4, 4, 1}));
    expect_error([&] { read_volume(test::shared_data("engine.nii.gz"), quiet(nullptr, "2")); },
                 {"--series 2", "DICOM series only"});
}

// The command line: voltex info on a folder, and --series.
TEST(Dicom, CliInfoAndSeriesOption) {
    REQUIRE_CTHEAD();
    TempDir dir;
    write_series(crop(source_crop(), {0, 0, 0}, {64, 64, 4}), dir, plain_names(4, "A"));
    write_series(crop(source_crop(), {0, 0, 0}, {16, 16, 3}), dir, plain_names(3, "B"),
                 [](uint32_t, DicomSliceSpec& s) { s.series_uid = "1.2.3.4"; s.series_number = 5; });
    const std::string out = dir.file("out.txt");
    const std::string cli = std::string(VOLTEX_CLI) + " info " + dir.str();
    EXPECT_NE(std::system((cli + " > " + out + " 2>&1").c_str()), 0);
    std::ifstream err(out);
    const std::string text{std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>()};
    EXPECT_NE(text.find("2 DICOM series"), std::string::npos) << text;
    EXPECT_EQ(std::system((cli + " --series 1.2.3.4 > " + out + " 2>&1").c_str()), 0);
    std::ifstream info(out);
    const std::string described{std::istreambuf_iterator<char>(info), std::istreambuf_iterator<char>()};
    EXPECT_NE(described.find("16 x 16 x 3"), std::string::npos) << described;
}

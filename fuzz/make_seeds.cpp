// Writes the seed corpus of every fuzz target into OUT/<target>/: small crops of the real CT
// data (../shared/data) and of the MRI template (mricron-data) in each format and layout the
// readers take, plus the shipped scenes and transfer functions. Seeds are made at build time
// rather than committed, so the repository stays small and the seeds follow the writers.
//
// Usage: fuzz_make_seeds OUT
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "codec/ktx2.h"
#include "slice_writers.h"
#include "volume/file_bytes.h"
#include "volume/nrrd_writer.h"
#include "volume/phantoms.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

namespace fs = std::filesystem;
using namespace voltex;

namespace {

fs::path out_root;
int written = 0;

std::string seed_path(const std::string& target, const std::string& name) {
    fs::create_directories(out_root / target);
    ++written;
    return (out_root / target / name).string();
}

void write_seed(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
    std::ofstream out(seed_path(target, name), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<uint8_t> read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> gzip(const std::vector<uint8_t>& data) {
    z_stream zs{};
    deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    std::vector<uint8_t> out(deflateBound(&zs, uLong(data.size())) + 64);
    zs.next_in = const_cast<Bytef*>(data.data());
    zs.avail_in = uInt(data.size());
    zs.next_out = out.data();
    zs.avail_out = uInt(out.size());
    deflate(&zs, Z_FINISH);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

void put16(std::vector<uint8_t>& b, std::size_t at, int v) {
    b[at] = uint8_t(v & 0xFF);
    b[at + 1] = uint8_t((v >> 8) & 0xFF);
}

std::vector<int32_t> slice_values(const Volume& v, uint32_t z, double offset = 0) {
    std::vector<int32_t> out;
    for (uint32_t y = 0; y < v.dims[1]; ++y)
        for (uint32_t x = 0; x < v.dims[0]; ++x) out.push_back(int32_t(v.at(x, y, z) + offset));
    return out;
}

// A crop of the Shepp-Logan phantom scaled to `scale` and stored as `type`.
Volume phantom_as(VoxelType type, float scale, std::array<uint32_t, 3> size) {
    Volume v = crop(make_shepp_logan_3d(32), {8, 8, 14}, size);
    for (float& x : v.f32()) x *= scale;
    return convert_type(v, type);
}

void nrrd_seeds(const Volume& ct, const Volume& engine) {
    const fs::path tmp = out_root / "tmp";
    fs::create_directories(tmp);
    int i = 0;
    for (const Volume* v : {&ct, &engine}) {
        for (bool gz : {false, true}) {
            const std::string p = (tmp / "x.nrrd").string();
            write_nrrd(*v, p, gz);
            write_seed("nrrd", "seed" + std::to_string(i++) + ".nrrd", read_all(p));
        }
    }
    const std::string detached = "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 2\nendian: big\n"
                                 "encoding: raw\nspacings: 1 1 2\ndata file: input.raw\n";
    write_seed("nrrd", "detached.nhdr", {detached.begin(), detached.end()});
    fs::remove_all(tmp);
}

// A real NIfTI header (or, without one, a minimal header of our own) with the dims of a small
// crop, then the crop's bytes.
void nifti_seeds(const std::string& real, const Volume& crop_u8, const std::string& name) {
    std::vector<uint8_t> f(352, 0);
    if (fs::exists(real)) {
        f = read_file_prefix(real, 352, Gunzip::Auto).bytes;
        if (f.size() < 352) return;
    } else {
        f[0] = 0x5C, f[1] = 0x01;                     // sizeof_hdr 348
        put16(f, 40, 3);                              // dim[0]
        f[110] = 0xB0, f[111] = 0x43;                 // vox_offset 352.0f
        std::memcpy(f.data() + 344, "n+1", 4);
    }
    put16(f, 42, int(crop_u8.dims[0]));
    put16(f, 44, int(crop_u8.dims[1]));
    put16(f, 46, int(crop_u8.dims[2]));
    put16(f, 70, 2);  // uint8
    put16(f, 72, 8);  // bitpix
    for (float x : values_of(crop_u8)) f.push_back(uint8_t(x));
    write_seed("nifti", name + ".nii", f);
    write_seed("nifti", name + ".nii.gz", gzip(f));
}

void raw_seeds(const Volume& ct) {
    // Options: dims (3 x u16 LE), type index, flags (bit 0 big endian, bit 1 gzip), offset, spacing.
    std::vector<uint8_t> data;
    for (float x : values_of(ct)) {
        const auto v = uint16_t(int16_t(x));
        data.push_back(uint8_t(v >> 8));
        data.push_back(uint8_t(v & 0xFF));
    }
    for (uint8_t flags : {uint8_t(1), uint8_t(3)}) {
        std::vector<uint8_t> f(12, 0);
        put16(f, 0, int(ct.dims[0]));
        put16(f, 2, int(ct.dims[1]));
        put16(f, 4, int(ct.dims[2]));
        f[6] = 1;  // i16
        f[7] = flags;
        f[11] = 1;
        const std::vector<uint8_t> body = flags & 2 ? gzip(data) : data;
        f.insert(f.end(), body.begin(), body.end());
        write_seed("raw", "ct" + std::to_string(flags) + ".raw", f);
    }
}

void dicom_seeds(const Volume& ct) {
    const char* syntaxes[] = {"1.2.840.10008.1.2.1", "1.2.840.10008.1.2", "1.2.840.10008.1.2.2",
                              "1.2.840.10008.1.2.5", "1.2.840.10008.1.2.4.70", "1.2.840.10008.1.2.4.80",
                              "1.2.840.10008.1.2.4.90"};
    int i = 0;
    for (const char* ts : syntaxes) {
        test::DicomSliceSpec s;
        s.columns = ct.dims[0];
        s.rows = ct.dims[1];
        s.stored = slice_values(ct, 1, -1024);
        s.intercept = -1024;
        s.position = {-10, -12, 33.5};
        s.pixel_spacing = {0.7, 0.7};
        s.transfer_syntax = ts;
        test::write_dicom_slice(seed_path("dicom", "ct" + std::to_string(i++) + ".dcm"), s);
    }
    test::DicomSliceSpec u8;
    u8.columns = ct.dims[0];
    u8.rows = ct.dims[1];
    u8.stored = slice_values(ct, 0);
    for (int32_t& v : u8.stored) v /= 16;
    u8.bits_allocated = u8.bits_stored = 8;
    u8.is_signed = false;
    test::write_dicom_slice(seed_path("dicom", "u8.dcm"), u8);
    test::DicomSliceSpec u12 = u8;
    u12.stored = slice_values(ct, 0);
    u12.bits_allocated = 16;
    u12.bits_stored = 12;
    u12.slope = 0.5;
    test::write_dicom_slice(seed_path("dicom", "u12.dcm"), u12);
}

void tiff_seeds(const Volume& engine) {
    auto page = [&](uint32_t z, int bits, int format) {
        test::TiffPage p;
        p.width = engine.dims[0];
        p.height = engine.dims[1];
        p.bits = bits;
        p.sample_format = format;
        for (uint32_t y = 0; y < p.height; ++y)
            for (uint32_t x = 0; x < p.width; ++x) p.values.push_back(engine.at(x, y, z) * (bits == 16 ? 100 : 1));
        return p;
    };
    test::write_tiff(seed_path("tiff", "u8.tif"), {page(0, 8, 1)});
    test::write_tiff(seed_path("tiff", "u16-lzw.tif"), {page(1, 16, 1)}, {5, 0});
    test::write_tiff(seed_path("tiff", "i16-deflate-tiled.tif"), {page(2, 16, 2)}, {8, 16});
    test::write_tiff(seed_path("tiff", "f32.tif"), {page(0, 32, 3)});
    test::write_tiff(seed_path("tiff", "pages.tif"), {page(0, 8, 1), page(1, 8, 1), page(2, 8, 1)}, {32773, 0});
}

void ktx2_seeds(const Volume& engine) {
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3}) {
        EncodedTexture t;
        t.encoding = e;
        t.dims = {8, 8, 2};
        t.bytes.resize(encoded_size(e, t.dims));
        const std::vector<float> values = values_of(engine);
        for (std::size_t i = 0; i < t.bytes.size(); ++i) t.bytes[i] = uint8_t(values[i % values.size()]);
        write_ktx2(t, seed_path("ktx2", std::string(e == Encoding::Bc3 ? "bc3" : "rgba8") + ".ktx2"),
                   {{"voltex.source", "engine.nii.gz"}});
    }
}

void copy_json(const std::string& target, const fs::path& folder) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
        if (entry.path().extension() == ".json") write_seed(target, entry.path().filename().string(), read_all(entry.path().string()));
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: fuzz_make_seeds OUT\n";
        return 2;
    }
    out_root = argv[1];
    const std::string source = VOLTEX_SOURCE_DIR;
    const std::string cthead = source + "/../shared/data/CThead_256x256x113_int16be.raw.gz";
    const std::string engine = source + "/../shared/data/engine.nii.gz";
    const std::string mri = "/usr/share/mricron/templates/ch2better.nii.gz";
    try {
        RawOptions o;
        o.dims = {256, 256, 113};
        o.type = VoxelType::I16;
        o.big_endian = true;
        o.spacing = {1, 1, 2};
        // Without the shared data (a checkout alone), a phantom in the same types stands in.
        const Volume ct = fs::exists(cthead) ? crop(read_volume(cthead, &o), {112, 96, 50}, {16, 16, 3})
                                             : phantom_as(VoxelType::I16, 3000, {16, 16, 3});
        const Volume eng = fs::exists(engine) ? crop(read_volume(engine, nullptr), {120, 120, 64}, {16, 12, 3})
                                              : phantom_as(VoxelType::U8, 255, {16, 12, 3});
        nrrd_seeds(ct, eng);
        nifti_seeds(engine, eng, "engine");
        if (fs::exists(mri)) nifti_seeds(mri, crop(read_volume(mri, nullptr), {140, 170, 150}, {12, 12, 3}), "ch2better");
        raw_seeds(ct);
        dicom_seeds(ct);
        tiff_seeds(eng);
        ktx2_seeds(eng);
        copy_json("scene", source + "/assets/scenes");
        copy_json("tf", source + "/assets/tf");
        copy_json("suite", source + "/tests/golden");
        // Every field of the suite format once (docs/ci.md), for the fuzzer to mutate.
        const std::string suite = R"({"name": "s", "description": "d",
            "defaults": {"max_diff": 2, "max_fraction": 0.001, "psnr": 40},
            "cases": [{"name": "a", "scene": "a.json", "golden": "a.png",
                       "tolerance": {"max_diff": 12, "max_fraction": 0, "psnr": null},
                       "options": {"width": 64, "height": 48, "spacing": 0.25, "encoding": "rgba8",
                                   "quality": "fast", "framebuffer": "rgba32f", "tf": "grayscale",
                                   "background": [0, 0.5, 1], "azimuth": -30, "elevation": 10, "zoom": 1.2,
                                   "fov": 40, "orthographic": true, "brick_size": 64, "division": [2, 1, 1]}}]})";
        write_seed("suite", "every_field.json", {suite.begin(), suite.end()});
    } catch (const std::exception& e) {
        std::cerr << "fuzz_make_seeds: " << e.what() << "\n";
        return 1;
    }
    std::cout << "fuzz_make_seeds: " << written << " seeds in " << out_root.string() << "\n";
    return 0;
}

// NIfTI-1 reading: decode the fixed 348-byte header by offsets, validate it, then read exactly
// vox_offset + dims * size bytes.
#include "volume/nifti_reader.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "util/error.h"
#include "volume/file_bytes.h"
#include "volume/raw_reader.h"

namespace voltex {
namespace {

constexpr std::size_t kHeaderSize = 348;

// Byte offsets of the fields voltex uses (NIfTI-1 header, nifti1.h).
constexpr std::size_t kDim = 40;         // int16[8]
constexpr std::size_t kDatatype = 70;    // int16
constexpr std::size_t kPixdim = 76;      // float[8]
constexpr std::size_t kVoxOffset = 108;  // float
constexpr std::size_t kSclSlope = 112;   // float
constexpr std::size_t kSclInter = 116;   // float
constexpr std::size_t kQformCode = 252;  // int16
constexpr std::size_t kSformCode = 254;  // int16
constexpr std::size_t kQuatern = 256;    // float[3]: b, c, d
constexpr std::size_t kQoffset = 268;    // float[3]
constexpr std::size_t kSrowX = 280;      // float[4] each, x, y, z rows
constexpr std::size_t kMagic = 344;      // char[4]

struct HeaderView {
    const uint8_t* p;
    bool big_endian;

    uint32_t u32(std::size_t at) const {
        const uint8_t* q = p + at;
        if (big_endian) {
            return uint32_t(q[0]) << 24 | uint32_t(q[1]) << 16 | uint32_t(q[2]) << 8 | q[3];
        }
        return uint32_t(q[3]) << 24 | uint32_t(q[2]) << 16 | uint32_t(q[1]) << 8 | q[0];
    }
    int16_t i16(std::size_t at) const {
        const uint8_t* q = p + at;
        return static_cast<int16_t>(big_endian ? q[0] << 8 | q[1] : q[1] << 8 | q[0]);
    }
    float f32(std::size_t at) const { return std::bit_cast<float>(u32(at)); }
};

const char* datatype_name(int code) {
    switch (code) {
        case 1: return "binary";
        case 2: return "uint8";
        case 4: return "int16";
        case 8: return "int32";
        case 16: return "float32";
        case 32: return "complex64";
        case 64: return "float64";
        case 128: return "rgb24";
        case 256: return "int8";
        case 512: return "uint16";
        case 768: return "uint32";
        case 1024: return "int64";
        case 1280: return "uint64";
        case 1536: return "float128";
        case 1792: return "complex128";
        case 2048: return "complex256";
        case 2304: return "rgba32";
        default: return "unknown";
    }
}

// How a datatype is stored and which VoxelType the volume reports.
struct StoredType {
    std::size_t size;
    VoxelType reported;
};

StoredType stored_type(int code, const std::string& path) {
    switch (code) {
        case 2: return {1, VoxelType::U8};
        case 4: return {2, VoxelType::I16};
        case 512: return {2, VoxelType::U16};
        case 16: return {4, VoxelType::F32};
        case 256: return {1, VoxelType::I8};
        case 8: return {4, VoxelType::F32};    // int32: no I32 voxel type (exact to 2^24)
        default:
            throw file_error(path, "NIfTI datatype " + std::to_string(code) + " (" +
                                       datatype_name(code) +
                                       ") is not supported (uint8, int16, uint16, float32, "
                                       "int8, int32)");
    }
}

// The grid's place in patient space: the sform when its code is set, else the qform, else none
// (pixdim alone is no world frame). NIfTI's world is RAS; voltex's patient space is LPS, so
// the first two rows change sign. Non-finite or singular matrices count as none.
std::optional<glm::dmat4> nifti_index_to_patient(const HeaderView& h, const std::array<double, 3>& spacing) {
    glm::dmat4 m(1.0);  // column-major: m[column][row]
    if (h.i16(kSformCode) > 0) {
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 4; ++col) m[col][row] = h.f32(kSrowX + 16 * std::size_t(row) + 4 * std::size_t(col));
    } else if (h.i16(kQformCode) > 0) {
        const double b = h.f32(kQuatern), c = h.f32(kQuatern + 4), d = h.f32(kQuatern + 8);
        const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
        const double qfac = h.f32(kPixdim) < 0 ? -1.0 : 1.0;
        const double r[3][3] = {{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
                                {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
                                {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}};
        const double scale[3] = {spacing[0], spacing[1], qfac * spacing[2]};
        for (int row = 0; row < 3; ++row) {
            for (int col = 0; col < 3; ++col) m[col][row] = r[row][col] * scale[col];
            m[3][row] = h.f32(kQoffset + 4 * std::size_t(row));
        }
    } else {
        return std::nullopt;
    }
    for (int col = 0; col < 4; ++col) m[col][0] = -m[col][0], m[col][1] = -m[col][1];  // RAS -> LPS
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 3; ++row)
            if (!std::isfinite(m[col][row])) return std::nullopt;
    if (std::abs(glm::determinant(glm::dmat3(m))) < 1e-12) return std::nullopt;
    return m;
}

double spacing_from(float pixdim) {
    const double s = std::abs(double(pixdim));
    return std::isfinite(s) && s > 0 ? s : 1.0;  // 0 or NaN: the writer did not know
}

}  // namespace

Volume read_nifti(const std::string& path) {
    const BytesPrefix head = read_file_prefix(path, kHeaderSize, Gunzip::Auto);
    if (head.bytes.size() < kHeaderSize) {
        throw file_error(path, "truncated NIfTI header: " + std::to_string(head.bytes.size()) +
                                   " bytes, NIfTI-1 needs 348");
    }
    const uint8_t* p = head.bytes.data();
    HeaderView h{p, false};
    if (h.u32(0) != kHeaderSize) {
        h.big_endian = true;
        if (h.u32(0) != kHeaderSize) {
            const uint32_t be = h.u32(0);
            h.big_endian = false;
            const uint32_t le = h.u32(0);
            if (le == 540 || be == 540) {
                throw file_error(path, "NIfTI-2 files are not supported (only NIfTI-1)");
            }
            throw file_error(path, "not a NIfTI-1 file (sizeof_hdr is " + std::to_string(le) +
                                       ", expected 348)");
        }
    }
    if (std::memcmp(p + kMagic, "ni1\0", 4) == 0) {
        throw file_error(path, "is the header of a two-file NIfTI pair (.hdr/.img); voltex "
                               "reads single-file .nii only");
    }
    if (std::memcmp(p + kMagic, "n+1\0", 4) != 0) {
        throw file_error(path, "not a single-file NIfTI-1 (magic is not 'n+1'; Analyze 7.5 "
                               "is not supported)");
    }

    const int ndim = h.i16(kDim);
    if (ndim < 3 || ndim > 7) {
        throw file_error(path, "NIfTI dim[0] is " + std::to_string(ndim) +
                                   "; voltex needs a 3D volume (dim[0] = 3)");
    }
    for (int k = 4; k <= ndim; ++k) {
        const int extra = h.i16(kDim + 2 * std::size_t(k));
        if (extra != 1) {
            throw file_error(path, "NIfTI dim[" + std::to_string(k) + "] is " +
                                       std::to_string(extra) +
                                       "; voltex reads one 3D volume (wrong dimension count)");
        }
    }
    const std::array<int64_t, 3> dims{h.i16(kDim + 2), h.i16(kDim + 4), h.i16(kDim + 6)};
    check_dims(dims, path);

    const int datatype = h.i16(kDatatype);
    const StoredType stored = stored_type(datatype, path);

    const float vox_offset = h.f32(kVoxOffset);
    if (!std::isfinite(vox_offset) || vox_offset < float(kHeaderSize) || vox_offset > 1e12f ||
        vox_offset != std::floor(vox_offset)) {
        throw file_error(path, "NIfTI vox_offset " + std::to_string(vox_offset) +
                                   " is not a whole byte position at or past the header (348)");
    }
    const auto offset = static_cast<std::size_t>(vox_offset);
    const std::size_t count =
        std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
    const std::size_t needed = count * stored.size;
    const std::size_t total = offset + needed;
    const std::string what = "vox_offset " + std::to_string(offset) + " + dims " +
                             dims_text(dims) + " of " + datatype_name(datatype);

    BytesPrefix content =
        read_exact_content(path, total, Gunzip::Auto, 0, what, "file", "the header lies about the size");

    Volume v;
    v.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
    v.source = path;
    for (int i = 0; i < 3; ++i) {
        v.spacing[i] = spacing_from(h.f32(kPixdim + 4 * std::size_t(i + 1)));
    }

    if (datatype == 8) {
        allocate_samples(v, stored.reported);
        const HeaderView samples{content.bytes.data() + offset, h.big_endian};
        std::vector<float>& f = v.f32();
        for (std::size_t i = 0; i < count; ++i) f[i] = float(static_cast<int32_t>(samples.u32(4 * i)));
    } else {
        take_samples(std::move(content.bytes), offset, stored.reported, h.big_endian, v);
    }

    // scl_slope 0 (or not finite) means no scaling, by the standard.
    const float slope = h.f32(kSclSlope);
    float inter = h.f32(kSclInter);
    if (!std::isfinite(inter)) inter = 0;
    if (std::isfinite(slope) && slope != 0) v.rescale = {slope, inter};

    std::array<double, 3> centre{0, 0, 0};
    if (h.i16(kQformCode) > 0) {
        for (int i = 0; i < 3; ++i) centre[i] = h.f32(kQoffset + 4 * std::size_t(i));
    } else if (h.i16(kSformCode) > 0) {
        for (int i = 0; i < 3; ++i) centre[i] = h.f32(kSrowX + 16 * std::size_t(i) + 12);
    }
    for (int i = 0; i < 3; ++i) {
        v.origin[i] = std::isfinite(centre[i]) ? centre[i] - 0.5 * v.spacing[i] : 0.0;
    }
    v.index_to_patient = nifti_index_to_patient(h, v.spacing);
    check_finite_values(v);
    return v;
}

}  // namespace voltex

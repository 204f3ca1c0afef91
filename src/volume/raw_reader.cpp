// Raw volume reading and the shared sample decoder.
#include "volume/raw_reader.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "util/error.h"
#include "volume/file_bytes.h"

namespace voltex {
namespace {

uint16_t load16(const uint8_t* p, bool big_endian) {
    return big_endian ? static_cast<uint16_t>(p[0] << 8 | p[1])
                      : static_cast<uint16_t>(p[1] << 8 | p[0]);
}

uint32_t load32(const uint8_t* p, bool big_endian) {
    if (big_endian) {
        return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
    }
    return uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0];
}

bool has_gz_suffix(const std::string& path) {
    if (path.size() < 3) return false;
    std::string tail = path.substr(path.size() - 3);
    for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return tail == ".gz";
}

}  // namespace

VoxelType parse_voxel_type(const std::string& text) {
    if (text == "u8" || text == "uint8") return VoxelType::U8;
    if (text == "i8" || text == "int8") return VoxelType::I8;
    if (text == "i16" || text == "int16") return VoxelType::I16;
    if (text == "u16" || text == "uint16") return VoxelType::U16;
    if (text == "f32" || text == "float") return VoxelType::F32;
    throw Error("unknown voxel type '" + text + "' (use u8, i8, i16, u16 or f32)");
}

void decode_samples(std::span<const uint8_t> bytes, bool big_endian, VoxelSamples& out) {
    std::visit(
        [&](auto& s) {
            using T = typename std::decay_t<decltype(s)>::value_type;
            if (bytes.size() != s.size() * sizeof(T)) {
                throw Error("internal: decode_samples got " + std::to_string(bytes.size()) + " bytes for " +
                            std::to_string(s.size()) + " samples");
            }
            const uint8_t* p = bytes.data();
            if constexpr (sizeof(T) == 1) {
                std::memcpy(s.data(), p, s.size());
            } else if constexpr (sizeof(T) == 2) {
                for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<T>(load16(p + 2 * i, big_endian));
            } else {
                for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::bit_cast<float>(load32(p + 4 * i, big_endian));
            }
        },
        out);
}

void take_samples(std::vector<uint8_t>&& bytes, std::size_t offset, VoxelType type, bool big_endian, Volume& v) {
    const std::size_t needed = v.voxel_count() * voxel_type_size(type);
    if (offset > bytes.size() || bytes.size() - offset < needed)
        throw Error("internal: take_samples got " + std::to_string(bytes.size()) + " bytes for offset " +
                    std::to_string(offset) + " + " + std::to_string(needed));
    if (type == VoxelType::U8) {
        bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(offset));
        bytes.resize(needed);
        v.samples = std::move(bytes);
        return;
    }
    allocate_samples(v, type);
    decode_samples(std::span(bytes).subspan(offset, needed), big_endian, v.samples);
}

Volume read_raw(const std::string& path, const RawOptions& options) {
    check_dims(options.dims, path);
    for (double s : options.spacing) {
        if (!std::isfinite(s) || s <= 0) {
            throw file_error(path, "raw spacing must be positive, got " + std::to_string(s));
        }
    }
    const std::size_t count = std::size_t(options.dims[0]) * std::size_t(options.dims[1]) *
                              std::size_t(options.dims[2]);
    const std::size_t needed = count * voxel_type_size(options.type);
    const std::string what = "offset " + std::to_string(options.offset) + " + dims " +
                             dims_text(options.dims) + " of " + voxel_type_name(options.type);
    if (options.offset > std::numeric_limits<std::size_t>::max() - needed) {
        throw file_error(path, "raw offset " + std::to_string(options.offset) + " is too large");
    }
    const std::size_t total = static_cast<std::size_t>(options.offset) + needed;

    // Only a .gz name means gzip: raw u8 data may well start with the bytes 1f 8b.
    const Gunzip mode = has_gz_suffix(path) ? Gunzip::Required : Gunzip::Never;
    BytesPrefix content =
        read_exact_content(path, total, mode, 0, what, "file", "the dims, type or offset do not match the file");

    Volume v;
    v.dims = {uint32_t(options.dims[0]), uint32_t(options.dims[1]), uint32_t(options.dims[2])};
    v.spacing = options.spacing;
    v.source = path;
    take_samples(std::move(content.bytes), options.offset, options.type, options.big_endian, v);
    check_finite_values(v);
    return v;
}

}  // namespace voltex

// Headerless ("raw") volumes: the caller says what the bytes are, the reader checks that the
// file holds exactly that many and decodes them. Also home of the sample decoder that the
// NRRD and NIfTI readers share, since their payloads are raw samples too.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "volume/volume.h"

namespace voltex {

struct RawOptions {
    std::array<int64_t, 3> dims{0, 0, 0};  // x, y, z; x varies fastest in the file
    VoxelType type = VoxelType::U8;
    bool big_endian = false;
    std::array<double, 3> spacing{1, 1, 1};
    uint64_t offset = 0;  // bytes to skip before the first sample (after gunzip for .gz)
    bool operator==(const RawOptions&) const = default;
};

// "u8", "i8", "i16", "u16", "f32" and the long spellings "uint8", "int8", "int16", "uint16", "float".
// Throws voltex::Error for anything else.
VoxelType parse_voxel_type(const std::string& text);

// Reads .raw or .raw.gz (gunzipped when the name ends in .gz). The content must hold exactly
// offset + dims*size bytes: fewer is truncated data, more means the dims, type or offset are
// wrong, and both are errors rather than guesses.
Volume read_raw(const std::string& path, const RawOptions& options);

// Decodes `bytes` into `out`, allocated for its type and count (bytes.size() must be
// count * the type's size), in the host's byte order. Byte order is the file's; the host is
// little endian or big endian, it does not matter, since bytes are assembled explicitly.
void decode_samples(std::span<const uint8_t> bytes, bool big_endian, VoxelSamples& out);

// Sets v's samples (v.dims already set) from the `type` samples in bytes[offset, offset +
// voxel count * size): u8 content becomes the samples as it is (the header bytes before it
// moved out), with no second buffer, no zero fill and no copy; other types are decoded.
void take_samples(std::vector<uint8_t>&& bytes, std::size_t offset, VoxelType type, bool big_endian, Volume& v);

}  // namespace voltex

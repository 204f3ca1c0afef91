// KTX 2.0 writer and reader (Khronos KTX File Format Specification, version 2.0).
//
// File layout as written here, all integers little-endian:
//   0    identifier           12 bytes  «KTX 20»\r\n\x1A\n
//   12   header               9 x u32   vkFormat, typeSize, pixelWidth, pixelHeight,
//                                       pixelDepth, layerCount, faceCount, levelCount,
//                                       supercompressionScheme
//   48   index                4 x u32 + 2 x u64: dfd offset/length, kvd offset/length,
//                                       sgd offset/length (none)
//   80   level index          3 x u64   byteOffset, byteLength, uncompressedByteLength
//   104  data format descriptor        dfdTotalSize, then one basic descriptor block
//        key/value data                u32 length, key NUL value, padding to 4, sorted by key
//        mip padding                   zeros up to lcm(texel block size, 4)
//        level 0                       the texture's bytes
#include "codec/ktx2.h"

#include <array>
#include <cstring>
#include <fstream>
#include <span>
#include <vector>

#include "util/atomic_file.h"
#include "util/error.h"

#ifndef VOLTEX_VERSION
#define VOLTEX_VERSION "unknown"
#endif

namespace voltex {
namespace {

constexpr std::array<uint8_t, 12> kIdentifier = {0xAB, 'K', 'T', 'X', ' ', '2',
                                                 '0',  0xBB, '\r', '\n', 0x1A, '\n'};
constexpr uint32_t kVkFormatR8 = 9;       // VK_FORMAT_R8_UNORM
constexpr uint32_t kVkFormatRgba8 = 37;   // VK_FORMAT_R8G8B8A8_UNORM
constexpr uint32_t kVkFormatR16 = 70;     // VK_FORMAT_R16_UNORM
constexpr uint32_t kVkFormatBc3 = 137;    // VK_FORMAT_BC3_UNORM_BLOCK
constexpr uint32_t kVkFormatBc4 = 139;    // VK_FORMAT_BC4_UNORM_BLOCK
// bc3 and bc3-gradient share vkFormat 137; this key says which one a file holds.
constexpr const char* kEncodingKey = "voltex.encoding";
constexpr std::size_t kHeaderSize = 80, kLevelIndexSize = 24;
constexpr uint32_t kMaxDim = 1u << 16;    // far above any device's maxImageDimension3D

// Data format descriptor constants (Khronos Data Format Specification 1.3).
constexpr uint32_t kDfModelRgbsda = 1, kDfModelBc3 = 130, kDfModelBc4 = 131;
constexpr uint32_t kDfPrimariesBt709 = 1, kDfTransferLinear = 1;
constexpr uint32_t kDfFlagPremultiplied = 1;
constexpr uint32_t kDfVersion = 2;        // KHR_DF_VERSIONNUMBER_1_3

struct Sample {
    uint32_t bit_offset, bit_length, channel, upper;  // bit_length is the count, not count-1
};

// The descriptor of each format: what vk2dfd produces, with the premultiplied flag where
// the texels are premultiplied colour.
struct Format {
    uint32_t vk_format, type_size, model, block_dim[2], bytes_plane0;
    std::vector<Sample> samples;
    bool premultiplied;
};

const Format& format_of(Encoding e) {
    static const Format rgba8{kVkFormatRgba8, 1, kDfModelRgbsda, {1, 1}, 4,
                              {{0, 8, 0, 255}, {8, 8, 1, 255}, {16, 8, 2, 255}, {24, 8, 15, 255}}, true};
    // BC3: the alpha half (channel 15) in bits 0-63, the colour half (channel 0) in 64-127.
    // bc3 holds straight colour (classify/classify.h); files of voltex before that carry
    // the premultiplied flag, which read_ktx2 reports.
    static const Format bc3{kVkFormatBc3, 1, kDfModelBc3, {4, 4}, 16,
                            {{0, 64, 15, 0xFFFFFFFFu}, {64, 64, 0, 0xFFFFFFFFu}}, false};
    static const Format bc3_gradient{kVkFormatBc3, 1, kDfModelBc3, {4, 4}, 16,
                                     {{0, 64, 15, 0xFFFFFFFFu}, {64, 64, 0, 0xFFFFFFFFu}}, false};
    static const Format r8{kVkFormatR8, 1, kDfModelRgbsda, {1, 1}, 1, {{0, 8, 0, 255}}, false};
    static const Format r16{kVkFormatR16, 2, kDfModelRgbsda, {1, 1}, 2, {{0, 16, 0, 65535}}, false};
    static const Format bc4{kVkFormatBc4, 1, kDfModelBc4, {4, 4}, 8, {{0, 64, 0, 0xFFFFFFFFu}}, false};
    switch (e) {
    case Encoding::Rgba8: return rgba8;
    case Encoding::Bc3: return bc3;
    case Encoding::Bc3Gradient: return bc3_gradient;
    case Encoding::R8: return r8;
    case Encoding::R16: return r16;
    case Encoding::Bc4: return bc4;
    }
    return rgba8;
}

void put32(std::vector<uint8_t>& b, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void put64(std::vector<uint8_t>& b, uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
uint32_t get32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t get64(const uint8_t* p) { return get32(p) | uint64_t(get32(p + 4)) << 32; }

std::size_t align_up(std::size_t v, std::size_t a) { return (v + a - 1) / a * a; }

std::vector<uint8_t> data_format_descriptor(const Format& f) {
    std::vector<uint8_t> d;
    uint32_t block_size = 24 + 16 * uint32_t(f.samples.size());
    put32(d, 4 + block_size);                       // dfdTotalSize
    put32(d, 0);                                    // vendorId KHR, descriptorType basic
    put32(d, kDfVersion | block_size << 16);        // versionNumber, descriptorBlockSize
    put32(d, f.model | kDfPrimariesBt709 << 8 | kDfTransferLinear << 16 |
                 (f.premultiplied ? kDfFlagPremultiplied : 0) << 24);
    put32(d, (f.block_dim[0] - 1) | (f.block_dim[1] - 1) << 8);  // dims 2, 3: 1 -> 0
    put32(d, f.bytes_plane0);                       // bytesPlane0..3
    put32(d, 0);                                    // bytesPlane4..7
    for (const Sample& s : f.samples) {
        put32(d, s.bit_offset | (s.bit_length - 1) << 16 | s.channel << 24);
        put32(d, 0);                                // samplePosition0..3
        put32(d, 0);                                // sampleLower
        put32(d, s.upper);                          // sampleUpper
    }
    return d;
}

std::vector<uint8_t> key_value_data(const std::map<std::string, std::string>& kv,
                                    const std::string& path) {
    std::vector<uint8_t> d;
    for (const auto& [key, value] : kv) {  // std::map: sorted by key bytes, as required
        if (key.empty() || key.find('\0') != std::string::npos)
            throw file_error(path, "key/value key must be non-empty and free of NUL bytes");
        put32(d, uint32_t(key.size() + 1 + value.size() + 1));
        d.insert(d.end(), key.begin(), key.end());
        d.push_back(0);
        d.insert(d.end(), value.begin(), value.end());
        d.push_back(0);
        d.resize(align_up(d.size(), 4), 0);  // valuePadding
    }
    return d;
}

}  // namespace

void write_ktx2(const EncodedTexture& t, const std::string& path,
                const std::map<std::string, std::string>& key_values) {
    const Format& f = format_of(t.encoding);
    const std::size_t size = encoded_size(t.encoding, t.dims);
    if (t.dims[0] == 0 || t.dims[1] == 0 || t.dims[2] == 0 || t.dims[0] > kMaxDim ||
        t.dims[1] > kMaxDim || t.dims[2] > kMaxDim)
        throw file_error(path, "cannot write a texture of " + std::to_string(t.dims[0]) + "x" +
                                   std::to_string(t.dims[1]) + "x" + std::to_string(t.dims[2]));
    if (t.bytes.size() != size)
        throw file_error(path, "texture holds " + std::to_string(t.bytes.size()) +
                                   " bytes, its dims need " + std::to_string(size));
    std::map<std::string, std::string> kv = key_values;
    kv["KTXwriter"] = std::string("voltex ") + VOLTEX_VERSION;
    kv[kEncodingKey] = encoding_name(t.encoding);
    std::vector<uint8_t> dfd = data_format_descriptor(f), kvd = key_value_data(kv, path);

    const std::size_t dfd_offset = kHeaderSize + kLevelIndexSize;
    const std::size_t kvd_offset = dfd_offset + dfd.size();
    const std::size_t data_offset = align_up(kvd_offset + kvd.size(), f.bytes_plane0);  // lcm(block, 4)

    std::vector<uint8_t> head(kIdentifier.begin(), kIdentifier.end());
    for (uint32_t v : {f.vk_format, f.type_size, t.dims[0], t.dims[1], t.dims[2], 0u, 1u, 1u, 0u})
        put32(head, v);  // typeSize 1 for 8-bit and block formats, 2 for r16; 0 layers, 1 face, 1 level
    put32(head, uint32_t(dfd_offset)), put32(head, uint32_t(dfd.size()));
    put32(head, kvd.empty() ? 0 : uint32_t(kvd_offset)), put32(head, uint32_t(kvd.size()));
    put64(head, 0), put64(head, 0);  // no supercompression global data
    put64(head, data_offset), put64(head, size), put64(head, size);
    head.insert(head.end(), dfd.begin(), dfd.end());
    head.insert(head.end(), kvd.begin(), kvd.end());
    head.resize(data_offset, 0);  // mipPadding

    write_file_atomically(path, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(head.data()), std::streamsize(head.size()));
        out.write(reinterpret_cast<const char*>(t.bytes.data()), std::streamsize(t.bytes.size()));
    });
}

namespace {

std::vector<uint8_t> read_whole_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw file_error(path, "cannot open file");
    std::streamoff end = in.tellg();
    if (end < 0) throw file_error(path, "cannot determine the file size");
    std::vector<uint8_t> bytes(static_cast<std::size_t>(end));
    in.seekg(0);
    if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
        throw file_error(path, "read failed");
    return bytes;
}

// Is [offset, offset + length) inside a file of `size` bytes? (No overflow.)
bool in_file(uint64_t offset, uint64_t length, std::size_t size) {
    return offset <= size && length <= size - offset;
}

void check_dfd(const uint8_t* d, uint32_t length, const Format& f, const std::string& path) {
    auto bad = [&](const std::string& what) {
        return file_error(path, "data format descriptor: " + what);
    };
    const uint32_t block_size = 24 + 16 * uint32_t(f.samples.size());
    if (length < 4 + 24) throw bad("too short");
    if (get32(d) != length) throw bad("dfdTotalSize disagrees with dfdByteLength");
    if (get32(d + 4) != 0) throw bad("first block is not a Khronos basic descriptor");
    if ((get32(d + 8) >> 16) != block_size || 4 + block_size > length)
        throw bad("descriptor block size does not fit the format");
    uint32_t w = get32(d + 12);
    if ((w & 0xFF) != f.model) throw bad("colour model does not match vkFormat");
    uint32_t dims = get32(d + 16);
    if ((dims & 0xFF) + 1 != f.block_dim[0] || ((dims >> 8) & 0xFF) + 1 != f.block_dim[1] ||
        (dims >> 16) != 0)
        throw bad("texel block dimensions do not match vkFormat");
    if (get32(d + 20) != f.bytes_plane0 || get32(d + 24) != 0)
        throw bad("bytes per plane do not match vkFormat");
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
        const uint8_t* s = d + 28 + 16 * i;
        const Sample& e = f.samples[i];
        uint32_t s0 = get32(s);
        // The channel byte may carry qualifier bits (linear, signed...); ours have none.
        if ((s0 & 0xFFFF) != e.bit_offset || ((s0 >> 16) & 0xFF) + 1 != e.bit_length ||
            (s0 >> 24) != e.channel)
            throw bad("sample " + std::to_string(i) + " does not match vkFormat");
    }
}

void read_key_values(const uint8_t* d, uint32_t length, const std::string& path,
                     std::map<std::string, std::string>& out) {
    std::size_t pos = 0;
    while (pos < length) {
        if (length - pos < 4) throw file_error(path, "key/value data: truncated entry");
        uint32_t n = get32(d + pos);
        pos += 4;
        if (n > length - pos) throw file_error(path, "key/value data: entry runs past its end");
        const char* kv = reinterpret_cast<const char*>(d + pos);
        const void* nul = std::memchr(kv, 0, n);
        if (!nul || nul == kv) throw file_error(path, "key/value data: entry without a key");
        std::size_t key_len = std::size_t(static_cast<const char*>(nul) - kv);
        std::string value(kv + key_len + 1, n - key_len - 1);
        if (!value.empty() && value.back() == '\0') value.pop_back();
        out[std::string(kv, key_len)] = value;
        pos = align_up(pos + n, 4);
    }
}

}  // namespace

EncodedTexture read_ktx2(const std::string& path, std::map<std::string, std::string>* key_values,
                         bool* premultiplied) {
    const std::vector<uint8_t> file = read_whole_file(path);
    const std::size_t size = file.size();
    const uint8_t* p = file.data();
    if (size < kHeaderSize + kLevelIndexSize)
        throw file_error(path, "too short for a KTX 2.0 file (" + std::to_string(size) + " bytes)");
    if (std::memcmp(p, kIdentifier.data(), kIdentifier.size()) != 0)
        throw file_error(path, "not a KTX 2.0 file (bad identifier)");

    const uint32_t vk_format = get32(p + 12), type_size = get32(p + 16);
    const uint32_t width = get32(p + 20), height = get32(p + 24), depth = get32(p + 28);
    const uint32_t layers = get32(p + 32), faces = get32(p + 36), levels = get32(p + 40);
    const uint32_t scheme = get32(p + 44);
    EncodedTexture t;
    if (vk_format == kVkFormatBc3) t.encoding = Encoding::Bc3;  // or bc3-gradient: the key says
    else if (vk_format == kVkFormatRgba8) t.encoding = Encoding::Rgba8;
    else if (vk_format == kVkFormatR8) t.encoding = Encoding::R8;
    else if (vk_format == kVkFormatR16) t.encoding = Encoding::R16;
    else if (vk_format == kVkFormatBc4) t.encoding = Encoding::Bc4;
    else throw file_error(path, "unsupported vkFormat " + std::to_string(vk_format) +
                                    " (expected 9 R8_UNORM, 37 R8G8B8A8_UNORM, 70 R16_UNORM, 137 BC3_UNORM_BLOCK"
                                    " or 139 BC4_UNORM_BLOCK)");
    // Height and depth 0 are 1D and 2D textures: one texel thick.
    t.dims = {width, std::max(height, 1u), std::max(depth, 1u)};
    if (width == 0 || t.dims[0] > kMaxDim || t.dims[1] > kMaxDim || t.dims[2] > kMaxDim)
        throw file_error(path, "implausible dimensions " + std::to_string(width) + "x" +
                                   std::to_string(height) + "x" + std::to_string(depth));
    if (layers > 1 || faces != 1 || levels > 1)
        throw file_error(path, "only single-level, single-face, non-array textures are supported");
    if (scheme != 0) throw file_error(path, "supercompressed files are not supported");

    const uint32_t dfd_offset = get32(p + 48), dfd_length = get32(p + 52);
    const uint32_t kvd_offset = get32(p + 56), kvd_length = get32(p + 60);
    const uint64_t sgd_length = get64(p + 72);
    const uint64_t level_offset = get64(p + 80), level_length = get64(p + 88);
    const uint64_t level_uncompressed = get64(p + 96);
    if (!in_file(dfd_offset, dfd_length, size) || dfd_offset % 4 != 0)
        throw file_error(path, "data format descriptor lies outside the file");
    if (!in_file(kvd_offset, kvd_length, size) || kvd_offset % 4 != 0)
        throw file_error(path, "key/value data lies outside the file");
    if (sgd_length != 0) throw file_error(path, "unexpected supercompression global data");

    std::map<std::string, std::string> kv;
    read_key_values(p + kvd_offset, kvd_length, path, kv);
    if (auto it = kv.find(kEncodingKey); it != kv.end()) {
        std::optional<Encoding> named = parse_encoding(it->second);
        if (!named || vk_format != format_of(*named).vk_format)
            throw file_error(path, std::string("key '") + kEncodingKey + "' = '" + it->second +
                                       "' does not name an encoding of vkFormat " + std::to_string(vk_format));
        t.encoding = *named;
    }
    const Format& f = format_of(t.encoding);
    if (type_size != f.type_size)
        throw file_error(path, "typeSize " + std::to_string(type_size) + ", expected " + std::to_string(f.type_size));
    check_dfd(p + dfd_offset, dfd_length, f, path);
    if (premultiplied) *premultiplied = ((get32(p + dfd_offset + 12) >> 24) & kDfFlagPremultiplied) != 0;

    const std::size_t expected = encoded_size(t.encoding, t.dims);
    if (level_length != expected || level_uncompressed != expected)
        throw file_error(path, "level 0 holds " + std::to_string(level_length) + " bytes, " +
                                   std::to_string(t.dims[0]) + "x" + std::to_string(t.dims[1]) +
                                   "x" + std::to_string(t.dims[2]) + " " +
                                   encoding_name(t.encoding) + " needs " + std::to_string(expected));
    if (!in_file(level_offset, level_length, size))
        throw file_error(path, "level 0 runs past the end of the file (truncated?)");
    if (level_offset % f.bytes_plane0 != 0)
        throw file_error(path, "level 0 is not aligned to its texel block size");
    t.bytes.assign(p + level_offset, p + level_offset + level_length);
    if (key_values) *key_values = std::move(kv);
    return t;
}

}  // namespace voltex

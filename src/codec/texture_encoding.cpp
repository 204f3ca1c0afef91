// Texture encodings: names, sizes, and the parallel encode / decode of whole volumes.
//
// Work is split by rows of blocks (or texel rows for the uncompressed encodings); each
// chunk writes its own part of the final buffer, so the bytes do not depend on the thread
// count.
#include "codec/texture_encoding.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "codec/bc3_block.h"
#include "codec/bc4_block.h"
#include "util/huge_pages.h"

namespace voltex {

const char* encoding_name(Encoding e) {
    switch (e) {
    case Encoding::Rgba8: return "rgba8";
    case Encoding::Bc3: return "bc3";
    case Encoding::R8: return "r8";
    case Encoding::R16: return "r16";
    case Encoding::Bc4: return "bc4";
    case Encoding::Bc3Gradient: return "bc3-gradient";
    }
    return "?";
}

const char* quality_name(Bc3Quality q) {
    switch (q) {
    case Bc3Quality::Fast: return "fast";
    case Bc3Quality::Balanced: return "balanced";
    case Bc3Quality::Best: return "best";
    }
    return "?";
}

std::optional<Encoding> parse_encoding(const std::string& s) {
    for (Encoding e : kAllEncodings)
        if (s == encoding_name(e)) return e;
    return std::nullopt;
}

std::string encoding_names() {
    std::string out;
    for (Encoding e : kAllEncodings) out += (out.empty() ? "" : ", ") + std::string(encoding_name(e));
    return out;
}

std::optional<Bc3Quality> parse_quality(const std::string& s) {
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best})
        if (s == quality_name(q)) return q;
    return std::nullopt;
}

std::size_t encoded_size(Encoding e, const std::array<uint32_t, 3>& d) {
    const std::size_t texels = std::size_t(d[0]) * d[1] * d[2];
    const std::size_t blocks = std::size_t((d[0] + 3) / 4) * ((d[1] + 3) / 4) * d[2];
    switch (e) {
    case Encoding::Rgba8: return 4 * texels;
    case Encoding::R8: return texels;
    case Encoding::R16: return 2 * texels;
    case Encoding::Bc4: return 8 * blocks;
    case Encoding::Bc3:
    case Encoding::Bc3Gradient: return 16 * blocks;
    }
    return 0;
}

namespace {

void check_volume(const RgbaVolume& v) {
    if (v.rgba.size() != 4 * v.voxel_count())
        throw std::invalid_argument("RgbaVolume: rgba holds " + std::to_string(v.rgba.size()) +
                                    " bytes, dims need " + std::to_string(4 * v.voxel_count()));
}

void check_size(const EncodedTexture& t) {
    if (t.bytes.size() != encoded_size(t.encoding, t.dims))
        throw std::invalid_argument("EncodedTexture: " + std::to_string(t.bytes.size()) +
                                    " bytes, dims and encoding need " +
                                    std::to_string(encoded_size(t.encoding, t.dims)));
}

// Rows of texels (x fastest) in chunks of about kBlocksPerChunk blocks' worth of texels.
template <typename Body>
bool for_texel_rows(std::array<uint32_t, 3> dims, WorkerPool& pool, const CancelToken* cancel,
                    const ProgressFn& progress, Body body) {
    const std::size_t rows = std::size_t(dims[1]) * dims[2];
    const std::size_t rows_per_chunk = std::max<std::size_t>(1, 16 * kBlocksPerChunk / std::max(1u, dims[0]));
    return pool.parallel_for(rows, rows_per_chunk, body, cancel, progress);
}

}  // namespace

std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool, Bc3Stats& stats,
                                             const CancelToken* cancel,
                                             const ProgressFn& progress) {
    if (e != Encoding::Rgba8 && e != Encoding::Bc3 && e != Encoding::Bc3Gradient)
        throw std::invalid_argument(std::string("encode_texture: ") + encoding_name(e) +
                                    " is a scalar encoding (encode_scalar_texture)");
    check_volume(src);
    stats = {};
    EncodedTexture t;
    t.encoding = e;
    t.dims = src.dims;
    resize_huge(t.bytes, encoded_size(e, src.dims));

    if (e == Encoding::Rgba8) {
        const std::size_t row = std::size_t(4) * src.dims[0];
        bool ok = for_texel_rows(src.dims, pool, cancel, progress, [&](std::size_t begin, std::size_t end) {
            std::memcpy(t.bytes.data() + begin * row, src.rgba.data() + begin * row, (end - begin) * row);
        });
        if (!ok) return std::nullopt;
        return t;
    }
    // bc3 and bc3-gradient are the same blocks; only what the channels mean differs.
    if (!encode_bc3_volume(src, q, pool, t.bytes.data(), &stats, cancel, progress)) return std::nullopt;
    return t;
}

std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool, const CancelToken* cancel,
                                             const ProgressFn& progress) {
    Bc3Stats stats;
    return encode_texture(src, e, q, pool, stats, cancel, progress);
}

std::optional<EncodedTexture> encode_scalar_texture(const ScalarTexels& src, Encoding e, Bc3Quality q,
                                                    WorkerPool& pool, const CancelToken* cancel,
                                                    const ProgressFn& progress) {
    if (e != Encoding::R8 && e != Encoding::R16 && e != Encoding::Bc4)
        throw std::invalid_argument(std::string("encode_scalar_texture: ") + encoding_name(e) +
                                    " is not r8, r16 or bc4");
    if (src.values.size() != src.voxel_count())
        throw std::invalid_argument("ScalarTexels: holds " + std::to_string(src.values.size()) +
                                    " values, dims need " + std::to_string(src.voxel_count()));
    EncodedTexture t;
    t.encoding = e;
    t.dims = src.dims;
    resize_huge(t.bytes, encoded_size(e, src.dims));
    const std::size_t w = src.dims[0];
    bool ok = true;
    if (e == Encoding::R8) {
        ok = for_texel_rows(src.dims, pool, cancel, progress, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin * w; i < end * w; ++i) t.bytes[i] = to_unorm8(src.values[i]);
        });
    } else if (e == Encoding::R16) {
        ok = for_texel_rows(src.dims, pool, cancel, progress, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin * w; i < end * w; ++i) {
                t.bytes[2 * i] = uint8_t(src.values[i] & 0xFF);  // R16_UNORM is little-endian
                t.bytes[2 * i + 1] = uint8_t(src.values[i] >> 8);
            }
        });
    } else {
        ok = encode_bc4_volume(src, q, pool, t.bytes.data(), nullptr, cancel, progress);
    }
    if (!ok) return std::nullopt;
    return t;
}

RgbaVolume decode_texture(const EncodedTexture& t, WorkerPool& pool, bc::Rounding rounding) {
    check_size(t);
    RgbaVolume v;
    v.dims = t.dims;
    if (t.encoding == Encoding::Rgba8) {
        v.rgba = t.bytes;
        return v;
    }
    v.rgba.resize(4 * v.voxel_count());
    if (t.encoding == Encoding::R8 || t.encoding == Encoding::R16 || t.encoding == Encoding::Bc4) {
        ScalarTexels s = decode_scalar_texture(t, pool, rounding);
        for (std::size_t i = 0; i < s.values.size(); ++i)
            std::memset(&v.rgba[4 * i], to_unorm8(s.values[i]), 4);
        return v;
    }
    // Named copies, not a structured binding: clang 14 (the fuzz and sanitizer build) cannot
    // capture bindings in the lambda below.
    const uint32_t w = t.dims[0], h = t.dims[1], d = t.dims[2];
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4;
    pool.parallel_for(std::size_t(bh) * d, block_rows_per_chunk(bw), [&](std::size_t begin, std::size_t end) {
        uint8_t texels[64];
        for (std::size_t r = begin; r < end; ++r) {
            uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
            for (uint32_t bx = 0; bx < bw; ++bx) {
                decode_bc3_block(t.bytes.data() + (r * bw + bx) * 16, texels, rounding);
                uint32_t nx = std::min(4u, w - 4 * bx), ny = std::min(4u, h - 4 * by);
                for (uint32_t y = 0; y < ny; ++y) {
                    uint8_t* dst = v.rgba.data() + 4 * ((std::size_t(z) * h + 4 * by + y) * w + 4 * bx);
                    std::memcpy(dst, texels + 16 * y, 4 * nx);
                }
            }
        }
    });
    return v;
}

ScalarTexels decode_scalar_texture(const EncodedTexture& t, WorkerPool& pool, bc::Rounding rounding) {
    check_size(t);
    ScalarTexels s;
    s.dims = t.dims;
    s.values.resize(s.voxel_count());
    const uint32_t w = t.dims[0], h = t.dims[1], d = t.dims[2];
    switch (t.encoding) {
    case Encoding::R8:
        for (std::size_t i = 0; i < s.values.size(); ++i) s.values[i] = uint16_t(t.bytes[i] * 257);
        return s;
    case Encoding::R16:
        for (std::size_t i = 0; i < s.values.size(); ++i)
            s.values[i] = uint16_t(t.bytes[2 * i] | t.bytes[2 * i + 1] << 8);
        return s;
    case Encoding::Bc4:
    case Encoding::Bc3Gradient: break;
    case Encoding::Rgba8:
    case Encoding::Bc3:
        throw std::invalid_argument(std::string("decode_scalar_texture: ") + encoding_name(t.encoding) +
                                    " holds no scalar");
    }
    const bool bc4 = t.encoding == Encoding::Bc4;
    const std::size_t block_bytes = bc4 ? 8 : 16;
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4;
    pool.parallel_for(std::size_t(bh) * d, block_rows_per_chunk(bw), [&](std::size_t begin, std::size_t end) {
        uint8_t values[16];
        for (std::size_t r = begin; r < end; ++r) {
            uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
            for (uint32_t bx = 0; bx < bw; ++bx) {
                bc::decode_alpha_half(t.bytes.data() + (r * bw + bx) * block_bytes, values, rounding);
                uint32_t nx = std::min(4u, w - 4 * bx), ny = std::min(4u, h - 4 * by);
                for (uint32_t y = 0; y < ny; ++y)
                    for (uint32_t x = 0; x < nx; ++x)
                        s.values[(std::size_t(z) * h + 4 * by + y) * w + 4 * bx + x] = uint16_t(values[4 * y + x] * 257);
            }
        }
    });
    return s;
}

}  // namespace voltex

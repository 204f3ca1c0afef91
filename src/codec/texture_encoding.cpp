// Texture encodings: names, sizes, and the parallel encode / decode of whole volumes.
//
// Work is split by rows of BC3 blocks (or texel rows for rgba8); each chunk writes its own
// part of the final buffer, so the bytes do not depend on the thread count.
#include "codec/texture_encoding.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "codec/bc3_block.h"

namespace voltex {

const char* encoding_name(Encoding e) {
    switch (e) {
    case Encoding::Rgba8: return "rgba8";
    case Encoding::Bc3: return "bc3";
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
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3})
        if (s == encoding_name(e)) return e;
    return std::nullopt;
}

std::optional<Bc3Quality> parse_quality(const std::string& s) {
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best})
        if (s == quality_name(q)) return q;
    return std::nullopt;
}

std::size_t encoded_size(Encoding e, const std::array<uint32_t, 3>& d) {
    if (e == Encoding::Rgba8) return std::size_t(4) * d[0] * d[1] * d[2];
    return std::size_t(16) * ((d[0] + 3) / 4) * ((d[1] + 3) / 4) * d[2];
}

namespace {

void check_volume(const RgbaVolume& v) {
    if (v.rgba.size() != 4 * v.voxel_count())
        throw std::invalid_argument("RgbaVolume: rgba holds " + std::to_string(v.rgba.size()) +
                                    " bytes, dims need " + std::to_string(4 * v.voxel_count()));
}

}  // namespace

std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool, Bc3Stats& stats,
                                             const CancelToken* cancel,
                                             const ProgressFn& progress) {
    check_volume(src);
    stats = {};
    EncodedTexture t;
    t.encoding = e;
    t.dims = src.dims;
    t.bytes.resize(encoded_size(e, src.dims));
    const auto [w, h, d] = src.dims;

    if (e == Encoding::Rgba8) {
        std::size_t row = std::size_t(4) * w, rows = std::size_t(h) * d;
        bool ok = pool.parallel_for(
            rows, block_rows_per_chunk(w / 4 + 1),
            [&](std::size_t begin, std::size_t end) {
                std::memcpy(t.bytes.data() + begin * row, src.rgba.data() + begin * row,
                            (end - begin) * row);
            },
            cancel, progress);
        if (!ok) return std::nullopt;
        return t;
    }

    if (!encode_bc3_volume(src, q, pool, t.bytes.data(), &stats, cancel, progress))
        return std::nullopt;
    return t;
}

std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool, const CancelToken* cancel,
                                             const ProgressFn& progress) {
    Bc3Stats stats;
    return encode_texture(src, e, q, pool, stats, cancel, progress);
}

RgbaVolume decode_texture(const EncodedTexture& t, WorkerPool& pool) {
    if (t.bytes.size() != encoded_size(t.encoding, t.dims))
        throw std::invalid_argument("EncodedTexture: " + std::to_string(t.bytes.size()) +
                                    " bytes, dims and encoding need " +
                                    std::to_string(encoded_size(t.encoding, t.dims)));
    RgbaVolume v;
    v.dims = t.dims;
    v.rgba.resize(4 * v.voxel_count());
    if (t.encoding == Encoding::Rgba8) {
        v.rgba = t.bytes;
        return v;
    }
    // Named copies, not a structured binding: clang 14 (the fuzz and sanitizer build) cannot
    // capture bindings in the lambda below.
    const uint32_t w = t.dims[0], h = t.dims[1], d = t.dims[2];
    const uint32_t bw = (w + 3) / 4, bh = (h + 3) / 4;
    pool.parallel_for(std::size_t(bh) * d, block_rows_per_chunk(bw), [&](std::size_t begin,
                                                                   std::size_t end) {
        uint8_t texels[64];
        for (std::size_t r = begin; r < end; ++r) {
            uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
            for (uint32_t bx = 0; bx < bw; ++bx) {
                decode_bc3_block(t.bytes.data() + (r * bw + bx) * 16, texels);
                uint32_t nx = std::min(4u, w - 4 * bx), ny = std::min(4u, h - 4 * by);
                for (uint32_t y = 0; y < ny; ++y) {
                    uint8_t* dst = v.rgba.data() +
                                   4 * ((std::size_t(z) * h + 4 * by + y) * w + 4 * bx);
                    std::memcpy(dst, texels + 16 * y, 4 * nx);
                }
            }
        }
    });
    return v;
}

}  // namespace voltex

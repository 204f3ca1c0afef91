#include "codec/peer_encoders.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "codec/bc3_block.h"

#if defined(VOLTEX_HAVE_PEERS)
// stb_dxt is a header library: its implementation lives in this file only. It uses memcpy
// without including <string.h>, and is not written for our warning flags.
#include <cstring>
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#define STB_DXT_STATIC
#define STB_DXT_IMPLEMENTATION
#include <stb/stb_dxt.h>
#include <squish.h>
#pragma GCC diagnostic pop
#endif

namespace voltex {

const char* peer_name(PeerEncoder p) {
    switch (p) {
    case PeerEncoder::StbNormal: return "stb-normal";
    case PeerEncoder::StbHighQual: return "stb-highqual";
    case PeerEncoder::SquishRangeFit: return "squish-rangefit";
    case PeerEncoder::SquishClusterFit: return "squish-clusterfit";
    }
    return "?";
}

#if defined(VOLTEX_HAVE_PEERS)

bool peers_available() { return true; }

namespace {

// Both libraries write BC3 as the alpha half (8 bytes) and then the colour half.
inline void encode_peer_block(PeerEncoder p, const uint8_t* texels, uint8_t* out) {
    switch (p) {
    case PeerEncoder::StbNormal: stb_compress_dxt_block(out, texels, 1, STB_DXT_NORMAL); break;
    case PeerEncoder::StbHighQual: stb_compress_dxt_block(out, texels, 1, STB_DXT_HIGHQUAL); break;
    case PeerEncoder::SquishRangeFit:
        squish::Compress(texels, out, squish::kDxt5 | squish::kColourRangeFit);
        break;
    case PeerEncoder::SquishClusterFit:
        squish::Compress(texels, out, squish::kDxt5 | squish::kColourClusterFit);
        break;
    }
}

}  // namespace

void encode_with_peer_into(const RgbaVolume& src, PeerEncoder p, WorkerPool& pool, uint8_t* out) {
    const uint32_t bw = (src.dims[0] + 3) / 4, bh = (src.dims[1] + 3) / 4;
    std::size_t chunk = std::max<std::size_t>(1, 1024 / std::max<uint32_t>(1, bw));
    pool.parallel_for(std::size_t(bh) * src.dims[2], chunk, [&](std::size_t begin, std::size_t end) {
        alignas(16) uint8_t texels[64];
        for (std::size_t r = begin; r < end; ++r) {
            uint32_t z = uint32_t(r / bh), by = uint32_t(r % bh);
            for (uint32_t bx = 0; bx < bw; ++bx) {
                gather_bc3_block(src, bx, by, z, texels);
                encode_peer_block(p, texels, out + (r * bw + bx) * 16);
            }
        }
    });
}

#else

bool peers_available() { return false; }

void encode_with_peer_into(const RgbaVolume&, PeerEncoder p, WorkerPool&, uint8_t*) {
    throw std::runtime_error(std::string("peer encoder ") + peer_name(p) +
                             ": not built in (needs libsquish-dev and libstb-dev)");
}

#endif

EncodedTexture encode_with_peer(const RgbaVolume& src, PeerEncoder p, WorkerPool& pool) {
    EncodedTexture t;
    t.encoding = Encoding::Bc3;
    t.dims = src.dims;
    t.bytes.resize(encoded_size(Encoding::Bc3, src.dims));
    encode_with_peer_into(src, p, pool, t.bytes.data());
    return t;
}

}  // namespace voltex

// Other BC3 encoders, for benchmarks only: stb_dxt (NORMAL, HIGHQUAL) and libsquish (range
// fit, cluster fit). Built in when VOLTEX_HAVE_PEERS is defined (CMake does so when
// libsquish-dev and libstb-dev are installed); otherwise peers_available() is false and
// encode_with_peer throws.
#pragma once
#include "codec/texture_encoding.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"

namespace voltex {

enum class PeerEncoder { StbNormal, StbHighQual, SquishRangeFit, SquishClusterFit };

// "stb-normal", "stb-highqual", "squish-rangefit", "squish-clusterfit".
const char* peer_name(PeerEncoder p);
bool peers_available();

// BC3 texture of the same layout as encode_texture(src, Encoding::Bc3, ...): blocks of
// edge-replicated texels, x fastest, then y, then z. squish runs with its default uniform
// colour metric (no perceptual weights), the metric the benchmark measures.
EncodedTexture encode_with_peer(const RgbaVolume& src, PeerEncoder p, WorkerPool& pool);
// The same blocks into `out` (encoded_size(Encoding::Bc3, src.dims) bytes).
void encode_with_peer_into(const RgbaVolume& src, PeerEncoder p, WorkerPool& pool, uint8_t* out);

}  // namespace voltex

// Speed and error of one BC3 encoder on one volume: what `voltex bench compress` reports.
#pragma once
#include <variant>

#include "codec/peer_encoders.h"
#include "codec/texture_encoding.h"
#include "volume/rgba_volume.h"

namespace voltex {

struct CodecMeasurement {
    double seconds_median = 0;     // one encode of the whole volume, median over the runs
    double mvoxels_per_s = 0;      // voxels of the volume / seconds_median / 1e6
    double psnr_rgb = 0;           // over all voxels, 255 peak; +inf where exact
    double psnr_alpha = 0;
    double psnr_rgba = 0;
    double psnr_rgba_nonconst = 0; // over the blocks whose texels are not all equal
    int max_error = 0;             // largest absolute channel error
    double fast_path_share = 0;    // blocks on a fast path (voltex encoders; 0 for peers)
    // The same on a decoder that truncates the interpolants (the fields above: one that
    // rounds them to nearest; bc_format.h).
    double psnr_rgba_truncate = 0;
    double psnr_rgba_nonconst_truncate = 0;
    EncodedTexture texture;        // the encoder's output, for measures of the picture
};

// Encodes `src` with `encoder` on a pool of `threads` threads: one warm-up, then `repeats`
// timed runs (at least 5; wall clock, median). Every run writes the output buffer that the
// warm-up allocated and touched, for peers as for ours: the time is the encoder's, without
// allocation and page faults. The errors compare decode_texture of the result with `src`,
// under both decoder roundings.
// Throws std::runtime_error for a peer that is not built in.
CodecMeasurement measure_codec(const RgbaVolume& src, std::variant<Bc3Quality, PeerEncoder> encoder,
                               unsigned threads, int repeats);

}  // namespace voltex

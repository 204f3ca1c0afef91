#include "codec/codec_benchmark.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "codec/bc3_block.h"

namespace voltex {
namespace {

double psnr(double squared_error, double samples) {
    if (squared_error == 0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(255.0 * 255.0 * samples / squared_error);
}

struct Errors {
    double rgb = 0, alpha = 0, nonconst = 0;
    uint64_t voxels = 0, nonconst_voxels = 0;
    int max_error = 0;
};

// Error sums of `dec` against `src`; a block of the BC3 grid (4x4 texels of one slice,
// clipped to the volume) is constant when its texels are all equal.
Errors compare(const RgbaVolume& src, const RgbaVolume& dec) {
    Errors e;
    const auto [w, h, d] = src.dims;
    for (uint32_t z = 0; z < d; ++z) {
        for (uint32_t by = 0; by < h; by += 4) {
            for (uint32_t bx = 0; bx < w; bx += 4) {
                uint32_t nx = std::min(4u, w - bx), ny = std::min(4u, h - by);
                uint32_t first;
                std::memcpy(&first, src.texel(bx, by, z), 4);
                bool constant = true;
                double block = 0;
                for (uint32_t y = 0; y < ny; ++y) {
                    const uint8_t* s = src.texel(bx, by + y, z);
                    const uint8_t* o = dec.texel(bx, by + y, z);
                    for (uint32_t i = 0; i < 4 * nx; ++i) {
                        int diff = std::abs(int(s[i]) - int(o[i]));
                        e.max_error = std::max(e.max_error, diff);
                        double sq = double(diff * diff);
                        ((i & 3) == 3 ? e.alpha : e.rgb) += sq;
                        block += sq;
                    }
                    for (uint32_t x = 0; x < nx; ++x) {
                        uint32_t px;
                        std::memcpy(&px, s + 4 * x, 4);
                        constant &= px == first;
                    }
                }
                e.voxels += nx * ny;
                if (!constant) e.nonconst += block, e.nonconst_voxels += nx * ny;
            }
        }
    }
    return e;
}

}  // namespace

CodecMeasurement measure_codec(const RgbaVolume& src, std::variant<Bc3Quality, PeerEncoder> encoder,
                               unsigned threads, int repeats) {
    WorkerPool pool(threads);
    repeats = std::max(repeats, 5);
    // Every run writes the same buffer, allocated and touched by the warm-up: the timing
    // is the encoder's, not the allocator's or the page faults' (which cost every encoder
    // the same, and dominate a fast encoder on a virtual machine).
    EncodedTexture result;
    result.encoding = Encoding::Bc3;
    result.dims = src.dims;
    result.bytes.resize(encoded_size(Encoding::Bc3, src.dims));
    Bc3Stats stats;
    auto run = [&] {
        if (const Bc3Quality* q = std::get_if<Bc3Quality>(&encoder))
            encode_bc3_volume(src, *q, pool, result.bytes.data(), &stats);
        else
            encode_with_peer_into(src, std::get<PeerEncoder>(encoder), pool, result.bytes.data());
    };
    run();  // warm-up: caches, lazily built tables of the peers
    std::vector<double> seconds;
    for (int i = 0; i < repeats; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        run();
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(seconds.begin(), seconds.end());
    CodecMeasurement m;
    m.seconds_median = seconds.size() % 2 ? seconds[seconds.size() / 2]
                                          : 0.5 * (seconds[seconds.size() / 2 - 1] + seconds[seconds.size() / 2]);
    m.mvoxels_per_s = double(src.voxel_count()) / m.seconds_median / 1e6;
    Errors e = compare(src, decode_texture(result, pool));
    m.psnr_rgb = psnr(e.rgb, 3.0 * double(e.voxels));
    m.psnr_alpha = psnr(e.alpha, double(e.voxels));
    m.psnr_rgba = psnr(e.rgb + e.alpha, 4.0 * double(e.voxels));
    m.psnr_rgba_nonconst = psnr(e.nonconst, 4.0 * double(e.nonconst_voxels));
    m.max_error = e.max_error;
    const Errors t = compare(src, decode_texture(result, pool, bc::Rounding::Truncate));
    m.psnr_rgba_truncate = psnr(t.rgb + t.alpha, 4.0 * double(t.voxels));
    m.psnr_rgba_nonconst_truncate = psnr(t.nonconst, 4.0 * double(t.nonconst_voxels));
    m.texture = std::move(result);
    if (std::holds_alternative<Bc3Quality>(encoder) && stats.blocks > 0)
        m.fast_path_share = double(stats.transparent_blocks + stats.constant_blocks) / double(stats.blocks);
    return m;
}

}  // namespace voltex

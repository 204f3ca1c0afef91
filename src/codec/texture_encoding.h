// Texture encodings of a classified volume and the conversion into them.
//
// An EncodedTexture is exactly the bytes a Vulkan 3D image of that format is filled with:
//  - rgba8: 4 bytes a texel, x fastest (VK_FORMAT_R8G8B8A8_UNORM);
//  - bc3:   16-byte BC3 blocks of 4x4 texels of one z slice (block extent 4x4x1), blocks
//           ordered x fastest, then y, then z; x and y are padded to a multiple of 4 by
//           replicating the last column / row (VK_FORMAT_BC3_UNORM_BLOCK).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "util/worker_pool.h"
#include "volume/rgba_volume.h"

namespace voltex {

enum class Encoding { Rgba8, Bc3 };
enum class Bc3Quality { Fast, Balanced, Best };

const char* encoding_name(Encoding e);        // "rgba8", "bc3"
const char* quality_name(Bc3Quality q);       // "fast", "balanced", "best"
std::optional<Encoding> parse_encoding(const std::string& s);
std::optional<Bc3Quality> parse_quality(const std::string& s);

struct EncodedTexture {
    Encoding encoding = Encoding::Rgba8;
    std::array<uint32_t, 3> dims{0, 0, 0};  // texels (not blocks)
    std::vector<uint8_t> bytes;
};

// Blocks per chunk of the parallel encode and decode loops, each chunk writing its own rows
// of the output. Measured on the MRI brain, 2 threads against 1: the fast BC3 encode scaled
// 1.80-1.87x with 1024-block chunks and 1.92-1.95x with 4096 (16384 gained nothing more).
// A chunk still takes only a few milliseconds at best quality, so cancellation and
// progress stay prompt.
constexpr std::size_t kBlocksPerChunk = 4096;

// Rows of `blocks_per_row` blocks in one chunk (at least one).
inline std::size_t block_rows_per_chunk(std::size_t blocks_per_row) {
    return blocks_per_row >= kBlocksPerChunk ? 1 : kBlocksPerChunk / (blocks_per_row ? blocks_per_row : 1);
}

// Bytes of a texture of that encoding and size (BC3: ceil(x/4)*ceil(y/4)*z*16).
std::size_t encoded_size(Encoding e, const std::array<uint32_t, 3>& dims);

// Encodes in the pool. Returns std::nullopt if `cancel` fired before the end.
std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool,
                                             const CancelToken* cancel = nullptr,
                                             const ProgressFn& progress = {});

// Inverse of encode_texture: what a GPU samples with nearest filtering.
RgbaVolume decode_texture(const EncodedTexture& t, WorkerPool& pool);

}  // namespace voltex

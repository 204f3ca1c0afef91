// Texture encodings of a volume and the conversion into them.
//
// Two families. Pre-classified encodings hold colour and opacity, the transfer function
// applied on the CPU (classify/classify.h); scalar encodings hold the scalar itself,
// quantised over the volume's scalar window, and the shader applies the TF.
//
// An EncodedTexture is exactly the bytes a Vulkan 3D image of that format is filled with,
// x fastest, then y, then z:
//  - rgba8:        premultiplied RGBA, 4 bytes a texel (VK_FORMAT_R8G8B8A8_UNORM);
//  - bc3:          pre-classified RGBA in 16-byte BC3 blocks (VK_FORMAT_BC3_UNORM_BLOCK);
//  - r8, r16:      the scalar, 1 or 2 bytes a texel (R8_UNORM, R16_UNORM);
//  - bc4:          the scalar in 8-byte BC4 blocks (VK_FORMAT_BC4_UNORM_BLOCK), 1/8 of rgba8;
//  - bc3-gradient: the gradient in BC3's colour half and the scalar in its alpha half
//                  (VK_FORMAT_BC3_UNORM_BLOCK), one fetch for shading.
// Block formats hold blocks of 4x4 texels of one z slice (block extent 4x4x1), blocks
// ordered x fastest, then y, then z; x and y are padded to a multiple of 4 by replicating
// the last column / row.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "codec/bc_format.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/scalar_texels.h"

namespace voltex {

enum class Encoding { Rgba8, Bc3, R8, R16, Bc4, Bc3Gradient };
// Encoder quality of the block encodings (bc3, bc4, bc3-gradient).
enum class Bc3Quality { Fast, Balanced, Best };

// Every encoding, in the order reports list them.
constexpr std::array<Encoding, 6> kAllEncodings = {Encoding::Rgba8, Encoding::Bc3, Encoding::R8,
                                                   Encoding::R16, Encoding::Bc4, Encoding::Bc3Gradient};

const char* encoding_name(Encoding e);        // "rgba8", "bc3", "r8", "r16", "bc4", "bc3-gradient"
const char* quality_name(Bc3Quality q);       // "fast", "balanced", "best"
std::optional<Encoding> parse_encoding(const std::string& s);
std::optional<Bc3Quality> parse_quality(const std::string& s);
std::string encoding_names();                 // "rgba8, bc3, r8, r16, bc4, bc3-gradient"

// The TF is applied in the shader to a scalar texture (not pre-classified).
constexpr bool is_scalar(Encoding e) { return e != Encoding::Rgba8 && e != Encoding::Bc3; }
// The texture carries the gradient for shading (bc3-gradient).
constexpr bool has_gradient(Encoding e) { return e == Encoding::Bc3Gradient; }
// The encoder quality matters (a block encoding).
constexpr bool is_block_encoded(Encoding e) {
    return e == Encoding::Bc3 || e == Encoding::Bc4 || e == Encoding::Bc3Gradient;
}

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

// Bytes of a texture of that encoding and size (BC3: ceil(x/4)*ceil(y/4)*z*16, BC4 8 a block).
std::size_t encoded_size(Encoding e, const std::array<uint32_t, 3>& dims);

// Encodes four-channel texels in the pool: rgba8, bc3, and bc3-gradient (gradient in RGB,
// scalar in A). Returns std::nullopt if `cancel` fired before the end. Throws
// std::invalid_argument for a scalar encoding.
std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool,
                                             const CancelToken* cancel = nullptr,
                                             const ProgressFn& progress = {});

// Encodes quantised scalars in the pool: r8, r16, bc4 (the 8-bit ones from the top byte,
// rounded). Throws std::invalid_argument for another encoding.
std::optional<EncodedTexture> encode_scalar_texture(const ScalarTexels& src, Encoding e, Bc3Quality q,
                                                    WorkerPool& pool,
                                                    const CancelToken* cancel = nullptr,
                                                    const ProgressFn& progress = {});

// Inverse of encode_texture: what a GPU samples with nearest filtering, as RGBA8 (scalar
// encodings: the scalar's top byte in every channel; bc3-gradient: as stored), on a decoder
// that rounds block interpolants as `rounding` says (bc_format.h).
RgbaVolume decode_texture(const EncodedTexture& t, WorkerPool& pool, bc::Rounding rounding = bc::Rounding::Nearest);

// Inverse of encode_scalar_texture for r8, r16 and bc4 (8-bit values times 257), and the
// alpha (scalar) of bc3-gradient.
ScalarTexels decode_scalar_texture(const EncodedTexture& t, WorkerPool& pool,
                                   bc::Rounding rounding = bc::Rounding::Nearest);

}  // namespace voltex

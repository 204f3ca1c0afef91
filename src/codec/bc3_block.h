// BC3 (DXT5) block codec: 4x4 RGBA8 texels <-> 16 bytes.
//
// Layout (Khronos Data Format Specification, "S3TC compressed texture image formats"):
//   bytes 0-1   alpha endpoints a0, a1
//   bytes 2-7   16 x 3-bit alpha indices, little-endian, texel 0 in the lowest bits
//               a0 >  a1: 8 values a0, a1, (6a0+a1)/7, ..., (a0+6a1)/7
//               a0 <= a1: 6 values a0, a1, (4a0+a1)/5, ..., (a0+4a1)/5, then 0 and 255
//   bytes 8-11  colour endpoints c0, c1 as little-endian RGB565 (red in the top bits)
//   bytes 12-15 16 x 2-bit colour indices: c0, c1, (2c0+c1)/3, (c0+2c1)/3 - BC3 always uses
//               the 4-colour interpretation, whatever the order of c0 and c1.
// Texels are in raster order inside the block (x fastest), RGBA8 each.
//
// The specification defines the interpolated values as exact rationals. The decoder here
// returns them rounded to the nearest 8-bit value, the closest an 8-bit result can be;
// hardware may differ from it by one step. The encoder measures error with this decoder.
#pragma once
#include <cstdint>
#include <optional>

#include "codec/texture_encoding.h"
#include "volume/rgba_volume.h"

namespace voltex {

// What encode_bc3_block_kind found: the fast paths the volume encoder counts.
enum class Bc3BlockKind : uint8_t {
    Transparent,  // all 64 bytes zero: the all-zero block, exact
    Constant,     // all 16 texels equal: optimal single-colour endpoints, exact alpha
    General,      // anything else
};

// Encodes 16 RGBA8 texels (raster order) into one BC3 block. Deterministic; thread-safe.
void encode_bc3_block(const uint8_t rgba[64], uint8_t out[16], Bc3Quality q);
// The same, and says which path the block took.
Bc3BlockKind encode_bc3_block_kind(const uint8_t rgba[64], uint8_t out[16], Bc3Quality q);

// Decodes one BC3 block into 16 RGBA8 texels (raster order).
void decode_bc3_block(const uint8_t in[16], uint8_t rgba[64]);

// Gathers the 4x4 texels of block (bx, by) of slice z, replicating the last column and row
// where the block passes the edge of the volume (the padding of the BC3 layout).
void gather_bc3_block(const RgbaVolume& v, uint32_t bx, uint32_t by, uint32_t z,
                      uint8_t rgba[64]);

// How many blocks of a volume took the fast paths. Filled by the encode_texture overload below.
struct Bc3Stats {
    uint64_t blocks = 0;              // BC3 blocks written
    uint64_t transparent_blocks = 0;  // of them all zero
    uint64_t constant_blocks = 0;     // of them constant but not all zero
};

// encode_texture (texture_encoding.h) that also counts the fast paths of a BC3 encode (for
// rgba8 only `blocks` stays 0). `stats` is overwritten, also when the encode is cancelled.
std::optional<EncodedTexture> encode_texture(const RgbaVolume& src, Encoding e, Bc3Quality q,
                                             WorkerPool& pool, Bc3Stats& stats,
                                             const CancelToken* cancel = nullptr,
                                             const ProgressFn& progress = {});

// The BC3 blocks of `src` into `out` (encoded_size(Encoding::Bc3, src.dims) bytes), in the
// layout of texture_encoding.h, on the pool. Returns false if `cancel` fired (then `out` is
// partly written). `stats` may be null. Bytes are the same for every thread count.
bool encode_bc3_volume(const RgbaVolume& src, Bc3Quality q, WorkerPool& pool, uint8_t* out,
                       Bc3Stats* stats = nullptr, const CancelToken* cancel = nullptr,
                       const ProgressFn& progress = {});

// Squared-error sum over the 64 channels of two blocks: a helper for tests and benchmarks.
uint32_t block_squared_error(const uint8_t a[64], const uint8_t b[64]);

}  // namespace voltex

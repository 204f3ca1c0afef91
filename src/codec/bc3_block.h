// BC3 (DXT5) block codec: 4x4 RGBA8 texels <-> 16 bytes, an alpha half (bytes 0-7) and a
// colour half (bytes 8-15) as bc_format.h lays them out. Texels are in raster order inside
// the block (x fastest), RGBA8 each.
//
// The specification defines the interpolated values as exact rationals. The decoder here
// returns them rounded to the nearest 8-bit value by default, the closest an 8-bit result
// can be, or truncated as some decoders do (bc::Rounding). The encoder measures error with
// the nearest rounding.
#pragma once
#include <cstdint>
#include <optional>

#include "codec/bc_format.h"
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
void decode_bc3_block(const uint8_t in[16], uint8_t rgba[64], bc::Rounding rounding = bc::Rounding::Nearest);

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

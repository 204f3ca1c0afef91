// BC4 (RGTC1, unsigned) block codec: 4x4 8-bit scalars <-> 8 bytes, laid out as the alpha
// half of a BC3 block (bc_format.h). The encoder is BC3's alpha encoder
// (bc3_alpha_endpoints.h) at the same quality levels.
#pragma once
#include <array>
#include <cstdint>

#include "codec/bc_format.h"
#include "codec/texture_encoding.h"
#include "volume/scalar_texels.h"

namespace voltex {

// Encodes 16 values (raster order) into one BC4 block. Deterministic; thread-safe.
void encode_bc4_block(const uint8_t values[16], uint8_t out[8], Bc3Quality q);

// Decodes one BC4 block into 16 values (raster order).
void decode_bc4_block(const uint8_t in[8], uint8_t values[16], bc::Rounding rounding = bc::Rounding::Nearest);

// The BC4 blocks of `src` (8-bit values: the top byte of each 16-bit one, rounded) into
// `out` (encoded_size(Encoding::Bc4, src.dims) bytes) on the pool. Returns false if
// `cancel` fired (then `out` is partly written). `constant_blocks` (may be null) counts the
// blocks of one value, which take the exact fast path. Bytes are the same for every thread
// count.
bool encode_bc4_volume(const ScalarTexels& src, Bc3Quality q, WorkerPool& pool, uint8_t* out,
                       uint64_t* constant_blocks = nullptr, const CancelToken* cancel = nullptr,
                       const ProgressFn& progress = {});

// The same from 8-bit values (x fastest, dims[0] * dims[1] * dims[2] of them), as the r8 and
// bc4 paths of the scene quantise them, without a 16-bit copy.
bool encode_bc4_bytes(const uint8_t* values, std::array<uint32_t, 3> dims, Bc3Quality q, WorkerPool& pool,
                      uint8_t* out, uint64_t* constant_blocks = nullptr, const CancelToken* cancel = nullptr,
                      const ProgressFn& progress = {});

}  // namespace voltex

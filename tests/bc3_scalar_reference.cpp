// The portable (scalar) BC3 and BC4 kernels as a reference for the SSE2 ones.
// tests/CMakeLists.txt compiles this file with src/codec/bc3_encode.cpp, bc4_encode.cpp and
// worker_pool.cpp a second time, with VOLTEX_BC_SCALAR and the namespace voltex renamed
// voltex_scalar, so both versions live in the test binary. These entry points take plain
// types so that callers need no renamed ones.
#include <cstring>

#include "codec/bc3_block.h"
#include "codec/bc4_block.h"
#include "util/worker_pool.h"

void bc3_scalar_reference_encode(const uint8_t* rgba, uint32_t w, uint32_t h, uint32_t d, int quality,
                                 uint8_t* out, uint64_t* transparent, uint64_t* constant) {
    voltex::RgbaVolume v;  // voltex_scalar::RgbaVolume here
    v.dims = {w, h, d};
    v.rgba.assign(rgba, rgba + 4 * v.voxel_count());
    voltex::WorkerPool pool(2);
    voltex::Bc3Stats stats;
    voltex::encode_bc3_volume(v, static_cast<voltex::Bc3Quality>(quality), pool, out, &stats);
    *transparent = stats.transparent_blocks, *constant = stats.constant_blocks;
}

void bc4_scalar_reference_encode(const uint16_t* values, uint32_t w, uint32_t h, uint32_t d, int quality,
                                 uint8_t* out, uint64_t* constant) {
    voltex::ScalarTexels s;
    s.dims = {w, h, d};
    s.values.assign(values, values + s.voxel_count());
    voltex::WorkerPool pool(2);
    voltex::encode_bc4_volume(s, static_cast<voltex::Bc3Quality>(quality), pool, out, constant);
}

// The BC3 decoder, on the arithmetic of bc_format.h, and the block error helper.
#include "codec/bc3_block.h"
#include "codec/bc_format.h"

namespace voltex {

void decode_bc3_block(const uint8_t in[16], uint8_t rgba[64], bc::Rounding rounding) {
    uint8_t alpha[16];
    bc::decode_alpha_half(in, alpha, rounding);
    bc::ColourPalette cp = bc::colour_palette(uint16_t(in[8] | in[9] << 8), uint16_t(in[10] | in[11] << 8), rounding);
    uint32_t cidx = uint32_t(in[12]) | uint32_t(in[13]) << 8 | uint32_t(in[14]) << 16 |
                    uint32_t(in[15]) << 24;
    for (int i = 0; i < 16; ++i) {
        int k = int(cidx >> (2 * i)) & 3;
        rgba[4 * i + 0] = uint8_t(cp.r[k]);
        rgba[4 * i + 1] = uint8_t(cp.g[k]);
        rgba[4 * i + 2] = uint8_t(cp.b[k]);
        rgba[4 * i + 3] = alpha[i];
    }
}

uint32_t block_squared_error(const uint8_t a[64], const uint8_t b[64]) {
    uint32_t e = 0;
    for (int i = 0; i < 64; ++i) {
        int d = a[i] - b[i];
        e += uint32_t(d * d);
    }
    return e;
}

}  // namespace voltex

// ScalarTexels: a volume's scalars quantised for a scalar texture (r8, r16, bc4 and the
// scalar of bc3-gradient): 0..65535 over the volume's scalar window (classify/scalar_window.h),
// x fastest. The 8-bit encodings keep the top byte, rounded.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace voltex {

struct ScalarTexels {
    std::array<uint32_t, 3> dims{0, 0, 0};
    std::vector<uint16_t> values;  // dims[0]*dims[1]*dims[2]

    std::size_t voxel_count() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
    uint16_t at(uint32_t x, uint32_t y, uint32_t z) const {
        return values[(std::size_t(z) * dims[1] + y) * dims[0] + x];
    }
};

// 16-bit quantised value -> the 8-bit texel value that decodes nearest to it.
constexpr uint8_t to_unorm8(uint16_t v) { return uint8_t((uint32_t(v) * 255 + 32767) / 65535); }

}  // namespace voltex

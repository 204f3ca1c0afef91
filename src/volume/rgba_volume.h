// RgbaVolume: a classified volume, premultiplied RGBA8 per voxel (x fastest, 4 bytes a voxel).
// The output of classification and the input of every texture encoder.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace voltex {

struct RgbaVolume {
    std::array<uint32_t, 3> dims{0, 0, 0};
    std::vector<uint8_t> rgba;  // 4 * dims[0]*dims[1]*dims[2] bytes

    std::size_t voxel_count() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
    const uint8_t* texel(uint32_t x, uint32_t y, uint32_t z) const {
        return &rgba[4 * ((std::size_t(z) * dims[1] + y) * dims[0] + x)];
    }
};

}  // namespace voltex

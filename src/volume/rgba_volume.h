// RgbaVolume: a classified volume, premultiplied RGBA8 per voxel (x fastest, 4 bytes a voxel).
// The output of classification and the input of every texture encoder.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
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

// The box [origin, origin + dims) of `v` into `out`, whose storage is kept where it is large
// enough (a slab loop reuses one buffer).
inline void cut_box_into(const RgbaVolume& v, std::array<uint32_t, 3> origin, std::array<uint32_t, 3> dims,
                         RgbaVolume& out) {
    out.dims = dims;
    out.rgba.resize(4 * out.voxel_count());
    for (uint32_t z = 0; z < dims[2]; ++z)
        for (uint32_t y = 0; y < dims[1]; ++y)
            std::memcpy(&out.rgba[4 * ((std::size_t(z) * dims[1] + y) * dims[0])],
                        v.texel(origin[0], origin[1] + y, origin[2] + z), 4 * std::size_t(dims[0]));
}

// The box [origin, origin + dims) of `v` as a volume of its own.
inline RgbaVolume cut_box(const RgbaVolume& v, std::array<uint32_t, 3> origin, std::array<uint32_t, 3> dims) {
    RgbaVolume out;
    cut_box_into(v, origin, dims, out);
    return out;
}

}  // namespace voltex

#include "scene/bricking.h"

#include <algorithm>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "util/error.h"

namespace voltex {
namespace {

// Interior spans along one axis. With a border voxel on each inner side, an image of size
// S holds S - 2 interior voxels in the middle of the axis and S - 1 at its ends.
std::vector<std::pair<uint32_t, uint32_t>> split_axis(uint32_t n, uint32_t image_size, uint32_t parts) {
    std::vector<std::pair<uint32_t, uint32_t>> spans;
    if (image_size == 0 || image_size >= n) {
        if (parts <= 1) return {{0, n}};
        uint32_t step = (n + parts - 1) / parts;
        for (uint32_t b = 0; b < n; b += step) spans.push_back({b, std::min(step, n - b)});
        return spans;
    }
    uint32_t begin = 0;
    while (begin < n) {
        uint32_t borders = (begin > 0 ? 1u : 0u) + 1u;  // assume a right neighbour...
        uint32_t len = image_size - borders;
        if (begin + len >= n) len = n - begin;          // ...unless this is the last brick
        spans.push_back({begin, len});
        begin += len;
    }
    return spans;
}

}  // namespace

std::vector<BrickPlan> plan_bricks(const std::array<uint32_t, 3>& dims, const BrickingSpec& spec,
                                   uint32_t max_image_dim) {
    if (max_image_dim < 8) max_image_dim = 8;
    std::array<std::vector<std::pair<uint32_t, uint32_t>>, 3> spans;
    for (int a = 0; a < 3; ++a) {
        uint32_t size = spec.image_size[a];
        uint32_t parts = std::max(1u, spec.division[a]);
        if (size != 0 && size < 4)
            throw Error("bricks: brick image size " + std::to_string(size) + " is too small (at least 4)");
        if (parts > dims[a])
            throw Error("bricks: cannot divide an axis of " + std::to_string(dims[a]) + " voxels into " +
                        std::to_string(parts) + " parts");
        spans[a] = split_axis(dims[a], size, parts);
        // Too long for the device even after the requested split: split to the device limit,
        // keeping images a multiple of 4 so BC3 blocks tile them.
        bool too_long = false;
        for (auto& s : spans[a]) too_long = too_long || s.second + 2 > max_image_dim;
        if (too_long) spans[a] = split_axis(dims[a], max_image_dim / 4 * 4, 1);
    }
    std::vector<BrickPlan> out;
    for (auto& sz : spans[2])
        for (auto& sy : spans[1])
            for (auto& sx : spans[0]) {
                BrickPlan b;
                std::pair<uint32_t, uint32_t> s[3] = {sx, sy, sz};
                for (int a = 0; a < 3; ++a) {
                    b.interior_origin[a] = s[a].first;
                    b.interior_dims[a] = s[a].second;
                    uint32_t lo = s[a].first > 0 ? s[a].first - 1 : 0;
                    uint32_t hi = std::min(dims[a], s[a].first + s[a].second + 1);
                    b.image_origin[a] = lo;
                    b.image_dims[a] = hi - lo;
                }
                out.push_back(b);
            }
    return out;
}

void mark_empty_bricks(std::vector<BrickPlan>& bricks, const RgbaVolume& rgba) {
    for (BrickPlan& b : bricks) {
        bool any = false;
        for (uint32_t z = 0; z < b.image_dims[2] && !any; ++z)
            for (uint32_t y = 0; y < b.image_dims[1] && !any; ++y) {
                const uint8_t* row = rgba.texel(b.image_origin[0], b.image_origin[1] + y, b.image_origin[2] + z);
                for (uint32_t x = 0; x < b.image_dims[0]; ++x)
                    if (row[4 * x + 3] != 0) {
                        any = true;
                        break;
                    }
            }
        b.empty = !any;
    }
}

RgbaVolume extract_brick(const RgbaVolume& rgba, const BrickPlan& b) {
    return cut_box(rgba, b.image_origin, b.image_dims);
}

VoxelBox brick_interior(const BrickPlan& b) {
    VoxelBox interior;
    for (int a = 0; a < 3; ++a) {
        interior.lo[a] = b.interior_origin[a];
        interior.hi[a] = b.interior_origin[a] + b.interior_dims[a];
    }
    return interior;
}

SliceBox voxel_box(const glm::dmat4& volume_unit_to_world, const std::array<uint32_t, 3>& dims,
                   const BrickPlan& b, const VoxelBox& part, const VoxelBox* limit) {
    const VoxelBox interior = brick_interior(b);
    glm::dvec3 u0, u1;
    SliceBox box;
    auto tex = [&](uint32_t voxel, int a) { return float((double(voxel) - b.image_origin[a]) / b.image_dims[a]); };
    for (int a = 0; a < 3; ++a) {
        u0[a] = double(part.lo[a]) / dims[a];
        u1[a] = double(part.hi[a]) / dims[a];
        box.tex_min[a] = tex(part.lo[a], a);
        box.tex_max[a] = tex(part.hi[a], a);
        uint32_t lo = interior.lo[a], hi = interior.hi[a];
        if (limit) lo = std::max(lo, limit->lo[a]), hi = std::min(hi, limit->hi[a]);
        box.slab_min[a] = tex(lo, a);
        box.slab_max[a] = tex(hi, a);
    }
    box.unit_to_world = glm::scale(glm::translate(volume_unit_to_world, u0), u1 - u0);
    return box;
}

SliceBox brick_box(const glm::dmat4& volume_unit_to_world, const std::array<uint32_t, 3>& dims,
                   const BrickPlan& b) {
    return voxel_box(volume_unit_to_world, dims, b, brick_interior(b));
}

}  // namespace voltex

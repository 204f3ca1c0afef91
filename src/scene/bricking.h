// Bricks: a volume split into a grid of boxes, each its own 3D image.
//
// Each brick's image holds its interior voxels plus one voxel of border on every side that
// has a neighbour, copied from that neighbour, so trilinear filtering at the seam reads the
// same texels the unbricked image would: bricked and unbricked renders agree. The renderer
// slices the interiors only, with texture coordinates that map them inside the image.
//
// Bricks come from a requested image size (a multiple of 4, so BC3 blocks are not padded
// except at the volume's edge), from a division pattern ("2 along z" = {1, 1, 2}), or
// automatically when the volume exceeds the largest 3D image the device takes.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "render/slice_geometry.h"
#include "volume/rgba_volume.h"

namespace voltex {

struct BrickingSpec {
    std::array<uint32_t, 3> image_size{0, 0, 0};  // brick image size per axis; 0 = whole axis
    std::array<uint32_t, 3> division{1, 1, 1};    // parts per axis (used if image_size is 0)
};

struct BrickPlan {
    std::array<uint32_t, 3> image_origin{}, image_dims{};        // voxels the image holds
    std::array<uint32_t, 3> interior_origin{}, interior_dims{};  // voxels the brick draws
    bool empty = false;  // nothing the scene can show: not encoded, not uploaded, not drawn
    float value_min = 0, value_max = 0;  // scalars of the image (scalar encodings)
};

// Plans bricks for a volume of `dims`. `max_image_dim` is the largest extent the device
// accepts per axis: any axis longer than that is split further, whatever the spec says.
// Throws voltex::Error for specs that cannot work (image size not > 2 with borders, ...).
std::vector<BrickPlan> plan_bricks(const std::array<uint32_t, 3>& dims, const BrickingSpec& spec,
                                   uint32_t max_image_dim);

// Sets BrickPlan::empty from the classified volume (alpha of every voxel in the image).
void mark_empty_bricks(std::vector<BrickPlan>& bricks, const RgbaVolume& rgba);

// The voxels of one brick's image.
RgbaVolume extract_brick(const RgbaVolume& rgba, const BrickPlan& brick);

// Voxels [lo, hi) of a volume.
struct VoxelBox {
    std::array<uint32_t, 3> lo, hi;
};

// The voxels a brick draws (its interior).
VoxelBox brick_interior(const BrickPlan& brick);

// The world box and texture coordinates (in the brick's image) of voxels of a brick; its
// slab limits (render/slice_geometry.h) are the brick's interior, cut to `limit` if given
// (a crop that keeps the textures whole).
SliceBox voxel_box(const glm::dmat4& volume_unit_to_world, const std::array<uint32_t, 3>& dims,
                   const BrickPlan& brick, const VoxelBox& part, const VoxelBox* limit = nullptr);

// The world box and texture coordinates of a brick's interior.
SliceBox brick_box(const glm::dmat4& volume_unit_to_world, const std::array<uint32_t, 3>& dims,
                   const BrickPlan& brick);

}  // namespace voltex

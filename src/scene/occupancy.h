// Fine empty-space skipping: which cells of a volume (cell^3 voxels, independent of the
// texture bricks) the TF shows anything of, and the few boxes that cover exactly those cells.
//
// The volume is summarised once, when its textures are made, per 4^3 block of voxels: the
// largest classified alpha (pre-classified encodings) or the value range (scalar encodings,
// whose TF can change without new textures). A cell is occupied if any block within
// occupancy_apron() voxels of it is: a sample drawn in the cell reads texels up to one voxel
// away (trilinear filtering), a BC block reaches three voxels beyond a voxel that shows (the
// decoded alpha of a transparent texel sharing a block with an opaque one may not be 0), and
// a composite slice's slab ends half a slice along the ray (draw_boxes in gpu_scene.h
// sizes it for the view and its drafts: 2.2 voxels at the default spacing and steps). So
// skipping a cell never drops a sample that could show.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "classify/scalar_window.h"
#include "classify/transfer_function.h"
#include "render/slice_geometry.h"
#include "scene/bricking.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

inline constexpr uint32_t kOccupancyBlock = 4;
inline constexpr uint32_t kOccupancyApron = 6;  // voxels: the least apron (see above)

// The apron for slabs that reach `half_slab` voxels (of the finest volume) along the ray from
// their slice: 1 + 3 voxels, and the slab's reach, at least 2.
uint32_t occupancy_apron(double half_slab);

// Per 4^3 block: the largest alpha, or the smallest and largest value.
struct OccupancySummary {
    std::array<uint32_t, 3> dims{};    // of the volume, voxels
    std::array<uint32_t, 3> blocks{};  // ceil(dims / 4)
    bool scalar = false;
    std::vector<uint8_t> alpha_max;    // pre-classified
    std::vector<float> lo, hi;         // scalar
    bool empty() const { return blocks[0] == 0; }
};

OccupancySummary summarise_alpha(const RgbaVolume& rgba, WorkerPool& pool);
// summarise_alpha(classify(v, tf)) without the classified volume: slab by slab.
OccupancySummary summarise_classified(const Volume& v, const TransferFunction& tf, ValueRange range,
                                      WorkerPool& pool);
OccupancySummary summarise_values(const Volume& scalars, WorkerPool& pool);

// region_range(v, r) from a scalar summary of v: the extremes of the summary's blocks that lie
// wholly inside r, and the voxels of the partial blocks at r's faces read from v (a brick's
// image with its borders starts off the 4-voxel grid). The same floats as region_range, for
// a few percent of its reads on a brick.
ValueRange summarised_region_range(const Volume& v, const OccupancySummary& s, const Region& r,
                                   WorkerPool* pool = nullptr);
// value_range(v) from a scalar summary of v (its blocks' extremes): the same floats.
ValueRange summarised_range(const OccupancySummary& s);

// Occupied cells of `cell` voxels (a multiple of 4): for a scalar summary, cells with a value
// the TF gives opacity > 0 (over the data range `range`, as the TF's space needs).
struct OccupancyGrid {
    uint32_t cell = 16;
    std::array<uint32_t, 3> cells{};
    std::vector<uint8_t> occupied;
};
OccupancyGrid occupancy_grid(const OccupancySummary& s, uint32_t cell, const TransferFunction& tf, ValueRange range,
                             uint32_t apron = kOccupancyApron);

// Boxes (voxel coordinates) covering the occupied cells inside the brick's interior, and
// nothing else of it: runs along x merged, then equal runs along y, then equal rectangles
// along z (greedy; disjoint boxes). Draw them with voxel_box (scene/bricking.h).
std::vector<VoxelBox> occupied_boxes(const OccupancyGrid& g, const BrickPlan& brick);

}  // namespace voltex

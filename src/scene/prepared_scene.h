// PreparedScene: a Scene with every volume read, classified and encoded on the CPU, and
// placed in the world. What the GPU side uploads, and what the CPU reference renders.
#pragma once
#include <string>
#include <vector>

#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "util/worker_pool.h"
#include "render/slice_geometry.h"
#include "scene/bricking.h"
#include "scene/scene.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

struct StageTimes {
    double read_ms = 0, classify_ms = 0, encode_ms = 0;
};

struct PreparedBrick {
    BrickPlan plan;
    EncodedTexture texture;   // what is uploaded
    SliceBox box;             // the brick's interior in the world
};

struct PreparedVolume {
    VolumeSpec spec;
    std::array<uint32_t, 3> dims{};
    std::array<double, 3> spacing{};
    VoxelType type = VoxelType::F32;
    TransferFunction tf;
    RgbaVolume rgba;                    // classified, premultiplied, whole volume
    std::vector<BrickPlan> plan;        // every brick, empty ones included
    std::vector<PreparedBrick> bricks;  // the non-empty bricks: encoded, uploaded, drawn
    SliceBox box;                       // the whole volume: unit cube -> world
    StageTimes times;
    std::string identity;               // what decides the texels: file, TF, rescale, resampling
    std::string cache_dir;              // encoded-texture cache; empty: none
    std::size_t cache_hits = 0;         // bricks loaded from the cache by the last encode
};

// Encoded bytes of the bricks left out because they are empty, and of the borders the
// bricking added (both in the volume's own encoding).
uint64_t skipped_brick_bytes(const PreparedVolume& v);
uint64_t border_bytes(const PreparedVolume& v);

struct PreparedScene {
    Scene scene;
    std::vector<PreparedVolume> volumes;  // visible volumes only
    glm::dvec3 centre{0.0};
    double radius = 1;
    double delta0 = 1;     // world size of one voxel of the finest volume (opacity reference)
    StageTimes times;      // summed over volumes
};

// The world placement of a volume of these dims and spacing under the spec's transform.
glm::dmat4 volume_unit_to_world(const VolumeSpec& spec, const std::array<uint32_t, 3>& dims,
                                const std::array<double, 3>& spacing);

struct PrepareOptions {
    uint32_t max_image_dim = 2048;  // largest 3D image extent of the device; bricks split to fit
    bool encode = true;             // false: classify and plan only (`voltex memory`)
    std::string cache_dir;          // encoded-texture cache folder; empty: no cache
};

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool, const PrepareOptions& options = {});

// One volume already in memory: rescale, classify, plan bricks, encode, place.
PreparedVolume prepare_volume(const VolumeSpec& spec, Volume vol, WorkerPool& pool,
                              const PrepareOptions& options = {});

// Recomputes centre, radius, delta0 and summed times from the scene's volumes.
void update_bounds(PreparedScene& scene);

// Re-encodes the non-empty bricks of one volume with another encoding/quality (the viewer's
// toggle, trade-off runs).
void reencode(PreparedVolume& v, Encoding e, Bc3Quality q, WorkerPool& pool);

}  // namespace voltex

// PreparedScene: a Scene with every volume read, classified and encoded on the CPU, and
// placed in the world. What the GPU side uploads, and what the CPU reference renders.
#pragma once
#include <string>
#include <vector>

#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "codec/worker_pool.h"
#include "render/slice_geometry.h"
#include "scene/scene.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

struct StageTimes {
    double read_ms = 0, classify_ms = 0, encode_ms = 0;
};

struct PreparedVolume {
    VolumeSpec spec;
    std::array<uint32_t, 3> dims{};
    std::array<double, 3> spacing{};
    VoxelType type = VoxelType::F32;
    TransferFunction tf;
    RgbaVolume rgba;          // classified, premultiplied
    EncodedTexture texture;   // what is uploaded
    SliceBox box;             // unit cube -> world
    StageTimes times;
};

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

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool);

// One volume already in memory: rescale, classify, encode, place.
PreparedVolume prepare_volume(const VolumeSpec& spec, Volume vol, WorkerPool& pool);

// Recomputes centre, radius, delta0 and summed times from the scene's volumes.
void update_bounds(PreparedScene& scene);

// Re-encodes one volume with another encoding/quality (the viewer's toggle, trade-off runs).
void reencode(PreparedVolume& v, Encoding e, Bc3Quality q, WorkerPool& pool);

}  // namespace voltex

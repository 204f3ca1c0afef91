// PreparedScene: a Scene with every volume read, placed in the world, and its textures made
// on the CPU (classified and encoded, or quantised for a scalar encoding). What the GPU side
// uploads, what the CPU reference renders, and what the viewer edits: the one model of a
// prepared volume.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "classify/scalar_window.h"
#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "render/slice_geometry.h"
#include "scene/bricking.h"
#include "scene/occupancy.h"
#include "scene/scene.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

class TextureSink;

struct StageTimes {
    double read_ms = 0, classify_ms = 0, encode_ms = 0;
};

// The process's peak resident bytes measured at the end of each stage of a volume's
// preparation (process-wide, so each includes what came before; util/process_memory.h).
struct StagePeaks {
    uint64_t read = 0, classify = 0, encode = 0, prepared = 0;  // prepared: after releasing what a render no longer needs
};

struct PreparedBrick {
    BrickPlan plan;
    EncodedTexture texture;   // what is uploaded
    SliceBox box;             // the brick's interior in the world
};

// Whether the brick's texture holds no host bytes: streamed to the device as it was encoded
// (PrepareOptions::sink), or dropped once uploaded (the viewer).
inline bool on_device_only(const PreparedBrick& b) {
    return b.texture.bytes.empty() && encoded_size(b.texture.encoding, b.texture.dims) > 0;
}

// What decides and holds a volume's textures; make_textures replaces all of it at once.
struct VolumeTextures {
    Encoding encoding = Encoding::Bc4;  // what every brick's texture holds
    Bc3Quality quality = Bc3Quality::Balanced;
    TransferFunction tf;                // pre-classified: baked in; scalar: applied by the shader
    ScalarWindow window;                // scalar encodings: the data values the textures span
    double gradient_scale = 0;          // bc3-gradient: what a stored gradient of length 1 is
    RgbaVolume rgba;                    // pre-classified encodings: the classified volume
    std::vector<BrickPlan> plan;        // every brick, empty ones included
    std::vector<PreparedBrick> bricks;  // the non-empty bricks: encoded, uploaded, drawn
    OccupancySummary occupancy;         // for fine empty-space skipping; empty: none (a scalar KTX2)
    double classify_ms = 0, encode_ms = 0;
    uint64_t peak_after_classify = 0, peak_after_encode = 0;  // resident bytes, process-wide
    std::size_t cache_hits = 0;         // bricks loaded from the cache
};

struct PreparedVolume {
    VolumeSpec spec;                    // as the scene asked (encoding may be auto)
    std::array<uint32_t, 3> dims{};
    std::array<double, 3> spacing{};
    VoxelType type = VoxelType::F32;
    // The scalars as classification sees them (read, resampled, rescaled); empty for a
    // KTX2 texture, whose textures are used as stored.
    Volume scalars;
    ValueRange range;                   // of the scalars: what a normalized TF spans
    SliceBox box;                       // the whole volume: unit cube -> world
    VolumeTextures textures;
    StageTimes times;
    StagePeaks peaks;
    std::string identity;               // what decides the texels besides TF and encoding
    std::string cache_dir;              // encoded-texture cache; empty: none

    bool editable() const { return !scalars.empty(); }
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

// The world placement of a volume of these dims and spacing under the spec's transform; a
// cropped volume's centre lies `crop_offset` (in the volume's own axes and units, before the
// spec's scale) from the centre of the whole.
// With spec.placement File the header's `index_to_patient` places it instead (crop and
// resampling have already moved that matrix), and the spec's transform moves it from there;
// throws voltex::Error naming `source` when the file has no world frame.
glm::dmat4 volume_unit_to_world(const VolumeSpec& spec, const std::array<uint32_t, 3>& dims,
                                const std::array<double, 3>& spacing, glm::dvec3 crop_offset = glm::dvec3(0.0),
                                const std::optional<glm::dmat4>& index_to_patient = std::nullopt,
                                const std::string& source = "");

struct PrepareOptions {
    uint32_t max_image_dim = 2048;  // largest 3D image extent of the device; bricks split to fit
    bool encode = true;             // false: classify and plan only (`voltex memory`)
    std::string cache_dir;          // encoded-texture cache folder; empty: no cache
    // Scalar encodings: keep every brick with values inside the window, not only those the
    // TF shows now, so that a TF edit needs no new brick (the viewer).
    bool for_tf_edits = false;
    bool skip_empty = true;  // false: encode every brick (projections; tests: skipping changes no pixel)
    // Scalar encodings: span the whole value range whatever the TF (comparisons with the
    // window rule).
    bool whole_range_window = false;
    // false: release a volume's samples (and a pre-classified volume's classified texels) as
    // soon as its textures are made, before the next volume is read. A headless render with
    // no CPU reference draws from the textures alone; the volume is then not editable.
    bool keep_scalars = true;
    // > 0: the device bytes the scene's textures may take (the heap, less what earlier volumes
    // took). A volume whose non-empty bricks need more is refused before it is classified or
    // encoded (an RGBA8 1024^3 volume would otherwise classify 4 GiB on the host first).
    uint64_t texture_budget = 0;
    // Where textures made slab by slab go instead of the host (a headless render's upload,
    // gpu/streamed_upload.h): those bricks keep no bytes (texture.bytes empty), and the sink
    // holds their images in brick order. Not with a cache, which stores the bytes. Bricks
    // made whole (rgba8 and bc3 cut from a whole classified volume) keep their bytes.
    TextureSink* sink = nullptr;
};

// (stage, fraction of that stage done): "classifying", "encoding". Called from the thread
// that runs the preparation.
using StageProgress = std::function<void(const char* stage, double fraction)>;

// What make_textures is asked for.
struct TextureRequest {
    Encoding encoding = Encoding::Bc4;
    Bc3Quality quality = Bc3Quality::Balanced;
    TransferFunction tf;
    // Scalar encodings: summarise_values(v.scalars) made already (prepare_volume takes the
    // value range from it), moved into the textures instead of scanning the volume again.
    OccupancySummary* values_summary = nullptr;
};

// Textures of an editable volume for `request`: classified (pre-classified encodings) or
// quantised over the window of the TF (scalar ones), bricks planned, empty ones skipped, the
// rest encoded (or loaded from the cache). Reads only the scalars, range, spec, dims, box,
// identity and cache folder of `v`, which never change once prepared, so a background
// thread may run it while `v` is drawn. std::nullopt if `cancel` fired.
std::optional<VolumeTextures> make_textures(const PreparedVolume& v, const TextureRequest& request,
                                            const PrepareOptions& options, WorkerPool& pool,
                                            const CancelToken* cancel = nullptr,
                                            const StageProgress& progress = {});

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool, const PrepareOptions& options = {});

// A visible volume of a scene as read from its file (empty for a KTX2 texture, which is read
// as a texture when prepared).
struct ReadVolume {
    VolumeSpec spec;
    std::optional<Volume> volume;
    double read_ms = 0;
    uint64_t peak_after_read = 0;  // process resident bytes
};

// Reads every visible volume, side by side on the pool's threads (the first stage of
// prepare_scene, apart so that a caller can start the device meanwhile). Every volume is read
// before any is prepared: placement auto needs to know whether all carry a world frame. A
// file that several volumes name with the same reading options is read once and copied.
std::vector<ReadVolume> read_scene_volumes(const Scene& scene, WorkerPool& pool);

// For each of `specs`, the index of the first spec that reads the same voxels (the same path,
// raw options and series; its own index if none comes before it).
std::vector<std::size_t> first_reads(const std::vector<VolumeSpec>& specs);
PreparedScene prepare_scene(const Scene& scene, std::vector<ReadVolume> reads, WorkerPool& pool,
                            const PrepareOptions& options = {});

// One volume already in memory: rescale, place, make its textures for the scene's settings.
PreparedVolume prepare_volume(const VolumeSpec& spec, Volume vol, const RenderSpec& render, WorkerPool& pool,
                              const PrepareOptions& options = {});

// Recomputes centre, radius, delta0 and summed times from the scene's volumes.
void update_bounds(PreparedScene& scene);

// Makes one volume's textures again with another encoding/quality and the same TF
// (trade-off runs). The volume must be editable.
void reencode(PreparedVolume& v, Encoding e, Bc3Quality q, WorkerPool& pool);

}  // namespace voltex

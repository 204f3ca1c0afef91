// The viewer's scene: per volume, what `voltex render` prepares (prepare_scene itself, so the
// same pixels for every format), plus what live editing needs: the scalars to classify
// again, the histogram the TF editor draws, the TF being edited, and the uploaded images.
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "gpu/gpu_resources.h"
#include "render/renderer.h"
#include "scene/prepared_scene.h"

namespace voltex {

struct ViewerVolume {
    VolumeSpec spec;                  // encoding/quality: what the uploaded images hold
    std::array<uint32_t, 3> dims{};
    std::array<double, 3> spacing{};
    glm::dmat4 unit_to_world{1.0};
    // Scalars as classification sees them (read, resampled, rescaled); immutable once
    // loaded. Empty for a pre-classified KTX2 texture, whose TF and encoding stay as they are.
    Volume scalar;
    std::string not_editable;         // why the TF cannot change; empty if it can
    ValueRange range;                 // of `scalar`: what a normalized TF spans
    std::vector<uint64_t> histogram;  // over `range`: kHistogramBins, or one per value of integer data
    TransferFunction tf;              // being edited; may be ahead of what is shown
    std::vector<PreparedBrick> bricks;  // boxes of the images below (texture bytes dropped)
    std::vector<GpuImage> images;       // one per non-empty brick
    std::size_t bricks_planned = 0;     // empty ones included
    std::map<Encoding, uint64_t> device_bytes_as;  // what the images would take in each encoding
    Encoding wanted_encoding = Encoding::Bc3;  // what the next encode produces (E key)
    bool visible = true;
};

constexpr int kHistogramBins = 256;

struct ViewerScene {
    Scene scene;
    std::vector<ViewerVolume> volumes;  // every volume of the scene, hidden ones too
    // Bounds of the volumes visible at the start, as prepare_scene computes them, so the
    // camera matches `voltex render`; they stay put when visibility changes.
    glm::dvec3 centre{0.0};
    double radius = 1;
    double delta0 = 1;
    uint32_t max_image_dim = 2048;
};

// Reads, classifies, encodes and uploads every volume of the scene.
ViewerScene load_viewer_scene(VulkanContext& ctx, const Scene& scene, WorkerPool& pool);

// What a background encode needs of a volume; all of it stays valid while the scene lives.
struct EncodeSource {
    const Volume* scalar = nullptr;  // null: the volume cannot be classified again
    VolumeSpec spec;
    glm::dmat4 unit_to_world{1.0};
    uint32_t max_image_dim = 2048;
};
EncodeSource encode_source(const ViewerScene& s, std::size_t volume);

struct EncodedVolume {
    TransferFunction tf;
    Encoding encoding = Encoding::Bc3;
    Bc3Quality quality = Bc3Quality::Balanced;
    std::size_t bricks_planned = 0;
    std::vector<PreparedBrick> bricks;  // non-empty ones, with their textures
    double classify_ms = 0, encode_ms = 0;
};

// (stage, fraction of that stage done); called from the encoding thread.
using StageProgress = std::function<void(const char* stage, double fraction)>;

// Classify with `tf`, plan bricks, skip empty ones, encode the rest: what prepare_volume and
// reencode do, plus cancellation and progress. std::nullopt if `cancel` fired.
std::optional<EncodedVolume> classify_and_encode(const EncodeSource& src, const TransferFunction& tf,
                                                 Encoding encoding, Bc3Quality quality, WorkerPool& pool,
                                                 const CancelToken* cancel = nullptr,
                                                 const StageProgress& progress = {});

// Replaces a volume's images with the encoded ones (waits for the device to be idle first,
// since the old images may be in use). Texture bytes are freed once uploaded.
void upload_volume(VulkanContext& ctx, ViewerScene& s, std::size_t volume, EncodedVolume&& enc);

// The boxes of the visible volumes; they point into the scene's images.
std::vector<DrawBox> draw_boxes(const ViewerScene& s);

// Device bytes of volume textures per encoding, from the memory ledger.
std::map<Encoding, uint64_t> texture_bytes_by_encoding(const MemoryLedger& ledger);

}  // namespace voltex

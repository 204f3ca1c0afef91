// The GPU side of a prepared scene: one 3D image per non-empty brick, the TF tables of each
// scalar-encoded volume, what the renderer draws, and the headless path (render, read
// back) that `voltex render` and the tests share.
#pragma once
#include <optional>
#include <vector>

#include "gpu/gpu_resources.h"
#include "render/blend_probe.h"
#include "render/renderer.h"
#include "render/tf_textures.h"
#include "scene/prepared_scene.h"

namespace voltex {

class StreamedUpload;

struct GpuVolume {
    std::vector<GpuImage> images;   // one per prepared brick, same order
    std::optional<TfTextures> tf;   // scalar encodings
};

struct GpuScene {
    std::vector<GpuVolume> volumes;  // one per prepared volume, same order
};

// Device bytes the scene's textures and render target need (from VkMemoryRequirements),
// checked against the budget and the device heap before anything is allocated: throws
// voltex::Error naming the bytes needed and available.
uint64_t check_scene_fits(VulkanContext& ctx, const PreparedScene& scene);

// The images of one volume's bricks (`index` names them in the ledger). Bricks with no bytes
// were streamed while they were encoded (PrepareOptions::sink): their images are taken from
// `streamed`, in brick order; the rest are uploaded.
std::vector<GpuImage> upload_brick_images(VulkanContext& ctx, const PreparedVolume& v, std::size_t index,
                                          StreamedUpload* streamed = nullptr);

// The images of one volume's bricks, and its TF tables for a scalar encoding (written for
// its TF; the pre-integration table is written by write_preintegration).
GpuVolume upload_volume(VulkanContext& ctx, const PreparedVolume& v, std::size_t index, const Shading& shading,
                        StreamedUpload* streamed = nullptr);

GpuScene upload_scene(VulkanContext& ctx, const PreparedScene& scene, StreamedUpload* streamed = nullptr);

// Writes the TF table of a scalar volume (after a TF edit) and its uniform block.
void write_tf(VulkanContext& ctx, GpuVolume& g, const PreparedVolume& v, const Shading& shading);

// Builds and writes the pre-integration tables of the scene's scalar volumes for slabs of
// `step` (world units), where they were built for another step. Returns the build time.
double write_preintegration(VulkanContext& ctx, GpuScene& g, const PreparedScene& scene, double step,
                            WorkerPool& pool);

// What the renderer draws: every volume, and the boxes of `g`'s bricks that the volume's TF
// shows anything of (a scalar brick uploaded for TF edits may show nothing now), or all of
// them for a projection blend mode. `cuts` (per volume, may be shorter) keeps only the voxels
// of a box of the volume's grid: the viewer's crop, which moves without a new encode (the
// textures stay whole, so unlike a scene's "crop" it frees no memory, and its faces
// interpolate with the voxels beyond them).
std::vector<DrawVolume> draw_volumes(const PreparedScene& scene, const GpuScene& g);
// The slice spacing (voxels) of the viewer's drafts and refined steps for a view at
// `spacing`: 4x it, at least 1 voxel.
constexpr double kDraftSpacingFactor = 4, kMinDraftSpacing = 1;
double draft_spacing(double spacing);

// `section`: the boxes a section view needs (every brick whole), as a scene's
// render.section does. `spacing` (voxels; 0: the scene's): the view's slice spacing. The
// occupancy boxes are sized for the longest slabs drawn with them, the view's or its
// drafts' (draft_spacing at one step a slice), so that a draft skips nothing it could show
// and the viewer's full frames draw the boxes, and so the pixels, of `voltex render` at that
// spacing.
std::vector<DrawBox> draw_boxes(const PreparedScene& scene, const GpuScene& g,
                                const std::vector<std::optional<VoxelBox>>& cuts = {}, bool section = false,
                                double spacing = 0);

// Device bytes of the early-termination mask the scene's render needs (0 where it has none:
// back to front, a projection or a section).
uint64_t mask_bytes(VulkanContext& ctx, const RenderSpec& r);

// The modes the scene's settings ask for.
RenderModes render_modes(const RenderSpec& r);
// The same for a prepared scene: a section view's plane resolved against the scene's centre.
RenderModes render_modes(const PreparedScene& scene);

// The render target's format: the scene's own, or for auto the choice for this device and
// the scene's slice count (render/blend_probe.h).
FramebufferChoice target_format(VulkanContext& ctx, const PreparedScene& scene);

struct HeadlessResult {
    Rgba8Image picture;
    FramebufferChoice framebuffer;  // what the target was, and why
    FrameInfo frame;
    Camera camera;
    double upload_ms = 0;
    double preintegration_ms = 0;   // building the pre-integration tables
    uint64_t device_bytes = 0;      // ledger total while rendering
    uint64_t texture_bytes = 0;     // ledger total of volume textures
    uint64_t peak_after_upload = 0, peak_after_frame = 0;  // process resident bytes (util/process_memory.h)
};

// The camera the scene's settings give for its bounds.
Camera scene_camera(const PreparedScene& scene);

// Upload (the bricks `streamed` holds are taken from it), render once, read back.
HeadlessResult render_headless(VulkanContext& ctx, const PreparedScene& scene, WorkerPool& pool,
                               StreamedUpload* streamed = nullptr);

}  // namespace voltex

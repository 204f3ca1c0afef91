// The viewer's scene: the prepared scene `voltex render` makes (prepare_scene itself, so the
// same pixels for every encoding), its GPU side, and per volume only what live editing adds:
// visibility, the histogram the TF editor draws, the TF being edited, and what each
// encoding would cost. PreparedVolume is the one model of a volume; its `textures` say what
// the GPU shows.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/texture_upload.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"

namespace voltex {

struct ViewerVolumeState {
    bool visible = true;
    TransferFunction tf;              // being edited; may be ahead of what is shown
    Encoding wanted = Encoding::Bc4;  // what the next encode produces
    std::vector<uint64_t> histogram;  // over the value range: kHistogramBins, or one per value of integer data
    std::map<Encoding, uint64_t> device_bytes_as;  // what the bricks would take in each encoding
    // The crop box being viewed, in voxels of the prepared volume's grid: the draw boxes are
    // cut to it, the textures stay as they are (draw_boxes), so it moves at once.
    std::optional<VoxelBox> crop;
};

constexpr int kHistogramBins = 256;

struct ViewerScene {
    // Every volume of the scene, hidden ones too; centre, radius and delta0 are those of the
    // volumes visible at the start, as prepare_scene computes them, so the camera matches
    // `voltex render`, and they stay put when visibility changes.
    PreparedScene prepared;
    GpuScene gpu;                          // same order
    std::vector<ViewerVolumeState> state;  // same order
    PrepareOptions options;                // what background encodes prepare with
};

// Reads, prepares (scalar encodings keep every brick with values in the window, so TF edits
// need no new brick) and uploads every volume of the scene. Texture bytes are freed once
// uploaded.
ViewerScene load_viewer_scene(VulkanContext& ctx, const Scene& scene, WorkerPool& pool);

// What a TF edit costs: for a scalar encoding whose window still fits, nothing but the TF
// tables (done at once, no device allocation); otherwise a background encode.
enum class TfEditCost { TablesOnly, Encode };
TfEditCost tf_edit_cost(const ViewerScene& s, std::size_t volume, const TransferFunction& tf, Encoding e);

// Shows `tf` on a scalar volume at once: writes its TF table (the pre-integration table is
// rebuilt before the next frame). Only when tf_edit_cost says TablesOnly.
void apply_tf_tables(VulkanContext& ctx, ViewerScene& s, std::size_t volume, const TransferFunction& tf);

// Replaces a volume's textures with encoded ones (waits for the device to be idle first,
// since the old images may be in use).
void upload_volume(VulkanContext& ctx, ViewerScene& s, std::size_t volume, VolumeTextures&& textures);

// The same without waiting: the new bricks' images are made and their copies submitted at
// once; the old images stay in use until finish_volume_upload swaps them, once done(). Both
// copies are on the device meanwhile: where there is no room for that, `textures` stays
// with the caller (std::nullopt), who falls back to upload_volume, which frees the old first.
struct PendingVolumeUpload {
    std::size_t volume = 0;
    VolumeTextures textures;
    std::vector<std::unique_ptr<PendingTextureUpload>> bricks;
    bool done() const;
};
std::optional<PendingVolumeUpload> start_volume_upload(VulkanContext& ctx, const ViewerScene& s, std::size_t volume,
                                                       VolumeTextures& textures);
// Nothing may still read the volume's old images (the caller waits for its renders).
void finish_volume_upload(VulkanContext& ctx, ViewerScene& s, PendingVolumeUpload&& upload);

// What the renderer draws: the visible volumes' bricks that their TF shows anything of,
// cut to their crop boxes; with `section`, every brick whole (draw_boxes).
std::vector<DrawBox> visible_boxes(const ViewerScene& s, bool section = false, double spacing = 0);

// Device bytes of volume textures per encoding, from the images the scene holds.
std::map<Encoding, uint64_t> texture_bytes_by_encoding(const ViewerScene& s);

}  // namespace voltex

#include "viewer/viewer_scene.h"

#include <algorithm>

#include "gpu/texture_upload.h"
#include "volume/volume_info.h"

namespace voltex {
namespace {

// Integer data with fewer distinct values than bins would leave every other bin empty (a
// comb); one bin per value then.
int histogram_bins(const PreparedVolume& v) {
    const double span = double(v.range.max) - double(v.range.min);
    if (v.type != VoxelType::F32 && span + 1 < kHistogramBins) return std::max(1, int(span) + 1);
    return kHistogramBins;
}

std::map<Encoding, uint64_t> bytes_as(VulkanContext& ctx, const PreparedVolume& v) {
    std::map<Encoding, uint64_t> out;
    for (Encoding e : kAllEncodings)
        for (const BrickPlan& p : v.textures.plan)
            if (!p.empty) out[e] += image_requirements(ctx, volume_image_desc(e, p.image_dims)).size;
    return out;
}

void drop_texture_bytes(PreparedVolume& v) {
    for (PreparedBrick& b : v.textures.bricks) b.texture.bytes = {};  // on the device now
}

}  // namespace

ViewerScene load_viewer_scene(VulkanContext& ctx, const Scene& scene, WorkerPool& pool) {
    ViewerScene s;
    s.options.max_image_dim = ctx.max_image_dim_3d();
    s.options.for_tf_edits = true;
    // prepare_scene leaves hidden volumes out; the viewer prepares them too, so that their
    // checkbox can show them. The bounds are those of the visible ones.
    Scene all = scene;
    for (VolumeSpec& v : all.volumes) v.visible = true;
    s.prepared = prepare_scene(all, pool, s.options);
    s.prepared.scene = scene;
    PreparedScene visible;
    visible.scene = scene;
    for (std::size_t i = 0; i < s.prepared.volumes.size(); ++i) {
        PreparedVolume& v = s.prepared.volumes[i];
        ViewerVolumeState st;
        st.visible = scene.volumes[i].visible;
        st.tf = v.textures.tf;
        st.wanted = v.textures.encoding;
        if (v.editable()) st.histogram = histogram(v.scalars, histogram_bins(v), v.range);
        st.device_bytes_as = bytes_as(ctx, v);
        s.state.push_back(std::move(st));
        if (scene.volumes[i].visible) visible.volumes.push_back(v);
    }
    if (!visible.volumes.empty()) {
        update_bounds(visible);
        s.prepared.centre = visible.centre, s.prepared.radius = visible.radius, s.prepared.delta0 = visible.delta0;
    }
    s.gpu = upload_scene(ctx, s.prepared);  // checks the budget over all volumes: hidden ones are uploaded too
    for (PreparedVolume& v : s.prepared.volumes) drop_texture_bytes(v);
    return s;
}

TfEditCost tf_edit_cost(const ViewerScene& s, std::size_t volume, const TransferFunction& tf, Encoding e) {
    const PreparedVolume& v = s.prepared.volumes.at(volume);
    const VolumeTextures& t = v.textures;
    if (e != t.encoding || !is_scalar(e)) return TfEditCost::Encode;
    return window_fits(t.window, tf, v.range) ? TfEditCost::TablesOnly : TfEditCost::Encode;
}

void apply_tf_tables(VulkanContext& ctx, ViewerScene& s, std::size_t volume, const TransferFunction& tf) {
    PreparedVolume& v = s.prepared.volumes.at(volume);
    v.textures.tf = tf;
    vkDeviceWaitIdle(ctx.device());  // the tables may be read by the last frame
    write_tf(ctx, s.gpu.volumes.at(volume), v, s.prepared.scene.render.shading);
}

namespace {

// The textures are in place and their images made: the tables, and what the volume no
// longer needs on the host.
void install_textures(VulkanContext& ctx, ViewerScene& s, std::size_t volume) {
    PreparedVolume& v = s.prepared.volumes.at(volume);
    GpuVolume& g = s.gpu.volumes.at(volume);
    if (is_scalar(v.textures.encoding)) {
        // A volume keeps its tables once it has them: later encodes only rewrite them.
        if (!g.tf) g.tf = create_tf_textures(ctx, "volume " + std::to_string(volume) + " '" + v.spec.path + "'");
        write_tf(ctx, g, v, s.prepared.scene.render.shading);
    }
    drop_texture_bytes(v);
    s.state.at(volume).device_bytes_as = bytes_as(ctx, v);
}

}  // namespace

void upload_volume(VulkanContext& ctx, ViewerScene& s, std::size_t volume, VolumeTextures&& textures) {
    vkDeviceWaitIdle(ctx.device());  // the old images may still be read by the last frame
    PreparedVolume& v = s.prepared.volumes.at(volume);
    GpuVolume& g = s.gpu.volumes.at(volume);
    g.images.clear();  // before the new ones: the peak stays at one copy
    v.textures = std::move(textures);
    g.images = upload_brick_images(ctx, v, volume);
    install_textures(ctx, s, volume);
}

bool PendingVolumeUpload::done() const {
    for (const auto& b : bricks)
        if (!b->done()) return false;
    return true;
}

std::optional<PendingVolumeUpload> start_volume_upload(VulkanContext& ctx, const ViewerScene& s, std::size_t volume,
                                                       VolumeTextures& textures) {
    PendingVolumeUpload up;
    up.volume = volume;
    const PreparedVolume& v = s.prepared.volumes.at(volume);
    try {
        for (std::size_t k = 0; k < textures.bricks.size(); ++k)
            up.bricks.push_back(std::make_unique<PendingTextureUpload>(
                ctx, textures.bricks[k].texture,
                "volume " + std::to_string(volume) + " brick " + std::to_string(k) + " '" + v.spec.path + "' (" +
                    encoding_name(textures.bricks[k].texture.encoding) + ")"));
    } catch (const Error&) {
        return std::nullopt;  // what was made goes with `up` (each waits for its copy)
    }
    up.textures = std::move(textures);
    return up;
}

void finish_volume_upload(VulkanContext& ctx, ViewerScene& s, PendingVolumeUpload&& up) {
    PreparedVolume& v = s.prepared.volumes.at(up.volume);
    GpuVolume& g = s.gpu.volumes.at(up.volume);
    std::vector<GpuImage> images;
    for (auto& b : up.bricks) images.push_back(b->take_image());
    g.images = std::move(images);  // the old ones are freed here
    v.textures = std::move(up.textures);
    install_textures(ctx, s, up.volume);
}

std::vector<DrawBox> visible_boxes(const ViewerScene& s, bool section, double spacing) {
    std::vector<DrawBox> out;
    std::vector<std::optional<VoxelBox>> cuts;
    for (const ViewerVolumeState& st : s.state) cuts.push_back(st.crop);
    for (const DrawBox& b : draw_boxes(s.prepared, s.gpu, cuts, section, spacing))
        if (s.state.at(b.volume).visible) out.push_back(b);
    return out;
}

std::map<Encoding, uint64_t> texture_bytes_by_encoding(const ViewerScene& s) {
    std::map<Encoding, uint64_t> out;
    for (std::size_t i = 0; i < s.gpu.volumes.size(); ++i)
        for (const GpuImage& img : s.gpu.volumes[i].images) out[s.prepared.volumes[i].textures.encoding] += img.bytes;
    return out;
}

}  // namespace voltex

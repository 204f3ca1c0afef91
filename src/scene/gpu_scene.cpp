#include "scene/gpu_scene.h"

#include <algorithm>
#include <chrono>

#include "gpu/streamed_upload.h"
#include "gpu/texture_upload.h"
#include "render/early_termination.h"
#include "util/process_memory.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

FramebufferChoice target_format(VulkanContext& ctx, const PreparedScene& scene) {
    const RenderSpec& r = scene.scene.render;
    if (r.framebuffer) return {*r.framebuffer, std::string(framebuffer_name(*r.framebuffer)) + " (asked for)"};
    // Planes of the scene's bounding sphere along the view: the most a frame can have.
    const double slices = 2 * scene.radius / (r.spacing * scene.delta0);
    return choose_framebuffer(ctx, slices);
}

uint64_t check_scene_fits(VulkanContext& ctx, const PreparedScene& scene) {
    uint64_t need = 0;
    for (const auto& v : scene.volumes)
        for (const auto& b : v.textures.bricks)
            need += image_requirements(ctx, volume_image_desc(b.texture.encoding, b.texture.dims)).size;
    ImageDesc target;
    // For auto, the larger of the two it may pick: the check allocates nothing, and the probe
    // that decides would.
    const auto& asked = scene.scene.render.framebuffer;
    target.format = vk_format(asked ? *asked : FramebufferFormat::Rgba32f);
    target.extent = {scene.scene.render.width, scene.scene.render.height, 1};
    target.usage = kRenderTargetUsage;
    need += image_requirements(ctx, target).size + mask_bytes(ctx, scene.scene.render);
    const uint64_t heap = ctx.device_heap_bytes();
    if (scene.scene.render.budget && need > *scene.scene.render.budget)
        throw Error(scene.scene.source + ": scene needs " + format_bytes(need) + " (" + std::to_string(need) +
                    " bytes) of device memory; the budget is " + format_bytes(*scene.scene.render.budget) + " (" +
                    std::to_string(*scene.scene.render.budget) + " bytes)");
    if (need > heap)
        throw Error(scene.scene.source + ": scene needs " + format_bytes(need) + " (" + std::to_string(need) +
                    " bytes) of device memory; the device heap of '" + ctx.device_name() + "' holds " +
                    format_bytes(heap) + " (" + std::to_string(heap) + " bytes)");
    return need;
}

std::vector<GpuImage> upload_brick_images(VulkanContext& ctx, const PreparedVolume& v, std::size_t index,
                                          StreamedUpload* streamed) {
    const VolumeTextures& t = v.textures;
    std::vector<TextureUpload> uploads;
    uploads.reserve(t.bricks.size());
    for (std::size_t k = 0; k < t.bricks.size(); ++k) {
        if (streamed && on_device_only(t.bricks[k])) continue;
        uploads.push_back({&t.bricks[k].texture, "volume " + std::to_string(index) + " brick " + std::to_string(k) +
                                                     " '" + v.spec.path + "' (" +
                                                     encoding_name(t.bricks[k].texture.encoding) + ")"});
    }
    std::vector<GpuImage> uploaded = upload_volume_textures(ctx, uploads);
    if (!streamed) return uploaded;
    // Streamed and uploaded images back in brick order.
    std::vector<GpuImage> images;
    images.reserve(t.bricks.size());
    std::size_t next = 0;
    for (const PreparedBrick& b : t.bricks) images.push_back(on_device_only(b) ? streamed->take() : std::move(uploaded[next++]));
    return images;
}

GpuVolume upload_volume(VulkanContext& ctx, const PreparedVolume& v, std::size_t index, const Shading& shading,
                        StreamedUpload* streamed) {
    GpuVolume g;
    const VolumeTextures& t = v.textures;
    g.images = upload_brick_images(ctx, v, index, streamed);
    if (is_scalar(t.encoding)) {
        g.tf = create_tf_textures(ctx, "volume " + std::to_string(index) + " '" + v.spec.path + "'");
        write_tf(ctx, g, v, shading);
    }
    return g;
}

void write_tf(VulkanContext& ctx, GpuVolume& g, const PreparedVolume& v, const Shading& shading) {
    if (!g.tf) return;
    write_tf_tables(ctx, *g.tf, make_tf_table(v.textures.tf, v.textures.window, v.range), nullptr);
    g.tf->preint_exponent = -1;  // the TF changed: the pre-integration table is stale
    write_volume_uniforms(*g.tf, v.box.unit_to_world, v.dims, shading, v.textures.window, v.range,
                          has_gradient(v.textures.encoding) ? v.textures.gradient_scale : 0.0);
}

GpuScene upload_scene(VulkanContext& ctx, const PreparedScene& scene, StreamedUpload* streamed) {
    check_scene_fits(ctx, scene);
    GpuScene g;
    for (std::size_t i = 0; i < scene.volumes.size(); ++i)
        g.volumes.push_back(upload_volume(ctx, scene.volumes[i], i, scene.scene.render.shading, streamed));
    if (streamed && streamed->ready() != 0)
        throw Error("streamed upload: " + std::to_string(streamed->ready()) + " streamed images belong to no brick");
    return g;
}

double write_preintegration(VulkanContext& ctx, GpuScene& g, const PreparedScene& scene, double step,
                            WorkerPool& pool) {
    auto t0 = std::chrono::steady_clock::now();
    const double exponent = step / scene.delta0;
    for (std::size_t i = 0; i < scene.volumes.size(); ++i) {
        GpuVolume& gv = g.volumes.at(i);
        if (!gv.tf || gv.tf->preint_exponent == exponent) continue;
        const PreparedVolume& v = scene.volumes[i];
        TfTable table = make_tf_table(v.textures.tf, v.textures.window, v.range);
        PreintegrationTable p = make_preintegration_table(table, exponent, pool);
        write_tf_tables(ctx, *gv.tf, table, &p);
    }
    return ms_since(t0);
}

std::vector<DrawVolume> draw_volumes(const PreparedScene& scene, const GpuScene& g) {
    std::vector<DrawVolume> out;
    for (std::size_t i = 0; i < scene.volumes.size(); ++i) {
        const VolumeTextures& t = scene.volumes[i].textures;
        out.push_back({t.encoding, g.volumes.at(i).tf ? &*g.volumes.at(i).tf : nullptr, t.window});
    }
    return out;
}

namespace {

std::optional<VoxelBox> intersect(const VoxelBox& a, const VoxelBox& b) {
    VoxelBox out;
    for (int k = 0; k < 3; ++k) {
        out.lo[k] = std::max(a.lo[k], b.lo[k]);
        out.hi[k] = std::min(a.hi[k], b.hi[k]);
        if (out.lo[k] >= out.hi[k]) return std::nullopt;
    }
    return out;
}

}  // namespace

double draft_spacing(double spacing) { return std::max(spacing * kDraftSpacingFactor, kMinDraftSpacing); }

std::vector<DrawBox> draw_boxes(const PreparedScene& scene, const GpuScene& g,
                                const std::vector<std::optional<VoxelBox>>& cuts, bool section, double spacing) {
    std::vector<DrawBox> out;
    const RenderSpec& r = scene.scene.render;
    section = section || r.section.has_value();
    // Fine skipping only where samples with no opacity draw nothing: composite blending (a
    // projection counts every sample inside the volume, a section shows every value).
    const bool composite = r.blend == BlendMode::Composite && !section;
    const bool fine = r.occupancy_cell > 0 && composite;
    // A composite slice's slab reaches half a slice each way, in voxels of the finest
    // volume, so at most as many of any other's: the view's slices (steps_per_slice steps),
    // or its drafts' at one step (steps_for_spacing keeps theirs no further apart than
    // that); a tenth more covers the longer path of oblique perspective rays. Every slab
    // reaches that far, pre-integrated or not: a point-sampled or pre-classified slice
    // samples the middle of each of its steps, the outermost almost half a slice away.
    const double view = spacing > 0 ? spacing : r.spacing;
    const double half_slab = 0.55 * std::max(view * steps_per_slice_at(r.steps_per_slice, view), draft_spacing(view));
    for (std::size_t i = 0; i < scene.volumes.size(); ++i) {
        const PreparedVolume& v = scene.volumes[i];
        const VolumeTextures& t = v.textures;
        const VoxelBox* cut = i < cuts.size() && cuts[i] ? &*cuts[i] : nullptr;
        std::optional<OccupancyGrid> grid;
        if (fine && !t.occupancy.empty())
            grid = occupancy_grid(t.occupancy, r.occupancy_cell, t.tf, v.range, occupancy_apron(half_slab));
        for (std::size_t k = 0; k < t.bricks.size() && k < g.volumes.at(i).images.size(); ++k) {
            const BrickPlan& p = t.bricks[k].plan;
            if (is_scalar(t.encoding) && composite && !any_visible(t.tf, v.range, p.value_min, p.value_max))
                continue;
            const GpuImage* image = &g.volumes[i].images[k];
            if (!grid && !cut) {
                out.push_back({image, t.bricks[k].box, uint32_t(i)});
                continue;
            }
            std::vector<VoxelBox> parts;
            if (grid) {
                parts = occupied_boxes(*grid, p);
            } else {
                parts.push_back(brick_interior(p));
            }
            for (const VoxelBox& whole : parts) {
                const std::optional<VoxelBox> part = cut ? intersect(whole, *cut) : std::optional<VoxelBox>(whole);
                if (part)
                    out.push_back({image, voxel_box(v.box.unit_to_world, v.dims, p, *part, cut), uint32_t(i),
                                   t.bricks[k].box});
            }
        }
    }
    return out;
}

RenderModes render_modes(const RenderSpec& r) {
    RenderModes m{r.blend, r.shading, r.preintegrated, r.window_level, r.clip_planes, r.cap_clip_planes, std::nullopt};
    m.compositing = r.compositing;
    m.steps_per_slice = steps_per_slice_at(r.steps_per_slice, r.spacing);
    return m;
}

uint64_t mask_bytes(VulkanContext& ctx, const RenderSpec& r) {
    return uses_termination_mask(r.blend, r.section.has_value(), r.compositing) ? termination_mask_bytes(ctx, r.width, r.height) : 0;
}

RenderModes render_modes(const PreparedScene& scene) {
    const RenderSpec& r = scene.scene.render;
    RenderModes m = render_modes(r);
    if (r.section) {
        // The plane's scalars, each drawn once: the maximum of one value is the value.
        m.section = section_plane(*r.section, scene.centre);
        m.blend = BlendMode::Mip;
    }
    return m;
}

Camera scene_camera(const PreparedScene& scene) {
    const RenderSpec& r = scene.scene.render;
    return make_orbit_camera(scene.scene.camera, scene.centre, scene.radius, r.width, r.height);
}

HeadlessResult render_headless(VulkanContext& ctx, const PreparedScene& scene, WorkerPool& pool,
                               StreamedUpload* streamed) {
    HeadlessResult out;
    const RenderSpec& r = scene.scene.render;
    out.camera = scene_camera(scene);
    auto t0 = std::chrono::steady_clock::now();
    // Refuses a scene over budget before allocating anything (streamed bricks were checked
    // against the device heap before they were encoded).
    GpuScene gpu = upload_scene(ctx, scene, streamed);
    out.upload_ms = ms_since(t0);
    out.peak_after_upload = resident_memory().peak;
    out.framebuffer = target_format(ctx, scene);
    const double step = r.spacing * scene.delta0;
    if (r.preintegrated) out.preintegration_ms = write_preintegration(ctx, gpu, scene, step, pool);
    Renderer renderer(ctx, {r.width, r.height, out.framebuffer.format, r.background});
    renderer.set_modes(render_modes(scene));
    renderer.set_scene(draw_volumes(scene, gpu), draw_boxes(scene, gpu));
    out.frame = renderer.render(out.camera, scene.centre, step, scene.delta0);
    out.device_bytes = ctx.ledger().total();
    out.texture_bytes = ctx.ledger().total(MemoryKind::VolumeTexture);
    out.picture = renderer.read_back();
    out.peak_after_frame = resident_memory().peak;
    return out;
}

}  // namespace voltex

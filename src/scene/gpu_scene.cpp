#include "scene/gpu_scene.h"

#include <chrono>

#include "gpu/texture_upload.h"

namespace voltex {

uint64_t check_scene_fits(VulkanContext& ctx, const PreparedScene& scene) {
    uint64_t need = 0;
    for (const auto& v : scene.volumes)
        for (const auto& b : v.bricks)
            need += image_requirements(ctx, volume_image_desc(b.texture.encoding, b.texture.dims)).size;
    ImageDesc target;
    target.format = vk_format(scene.scene.render.framebuffer);
    target.extent = {scene.scene.render.width, scene.scene.render.height, 1};
    target.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    need += image_requirements(ctx, target).size;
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

GpuScene upload_scene(VulkanContext& ctx, const PreparedScene& scene) {
    check_scene_fits(ctx, scene);
    GpuScene g;
    std::size_t count = 0;
    for (const auto& v : scene.volumes) count += v.bricks.size();
    g.images.reserve(count);  // boxes point into images: no reallocation
    for (std::size_t i = 0; i < scene.volumes.size(); ++i) {
        const PreparedVolume& v = scene.volumes[i];
        for (std::size_t k = 0; k < v.bricks.size(); ++k) {
            std::string purpose = "volume " + std::to_string(i) + " brick " + std::to_string(k) + " '" +
                                  v.spec.path + "' (" + encoding_name(v.bricks[k].texture.encoding) + ")";
            g.images.push_back(upload_volume_texture(ctx, v.bricks[k].texture, purpose));
            g.boxes.push_back({&g.images.back(), v.bricks[k].box});
        }
    }
    return g;
}

Camera scene_camera(const PreparedScene& scene) {
    const RenderSpec& r = scene.scene.render;
    return make_orbit_camera(scene.scene.camera, scene.centre, scene.radius, r.width, r.height);
}

HeadlessResult render_headless(VulkanContext& ctx, const PreparedScene& scene) {
    HeadlessResult out;
    const RenderSpec& r = scene.scene.render;
    out.camera = scene_camera(scene);
    auto t0 = std::chrono::steady_clock::now();
    GpuScene gpu = upload_scene(ctx, scene);
    out.upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    Renderer renderer(ctx, {r.width, r.height, r.framebuffer, r.background});
    renderer.set_boxes(gpu.boxes);
    out.frame = renderer.render(out.camera, scene.centre, r.spacing * scene.delta0, scene.delta0);
    out.device_bytes = ctx.ledger().total();
    out.texture_bytes = ctx.ledger().total(MemoryKind::VolumeTexture);
    out.picture = renderer.read_back();
    return out;
}

}  // namespace voltex

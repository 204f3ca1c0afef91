// The GPU side of a prepared scene: one 3D image per volume, the boxes the renderer draws,
// and the headless path (render, read back) that `voltex render` and the tests share.
#pragma once
#include <vector>

#include "gpu/gpu_resources.h"
#include "render/renderer.h"
#include "scene/prepared_scene.h"

namespace voltex {

struct GpuScene {
    std::vector<GpuImage> images;  // one per prepared volume, same order
    std::vector<DrawBox> boxes;
};

// Device bytes the scene's textures and render target need (from VkMemoryRequirements),
// checked against the budget and the device heap before anything is allocated: throws
// voltex::Error naming the bytes needed and available.
uint64_t check_scene_fits(VulkanContext& ctx, const PreparedScene& scene);

GpuScene upload_scene(VulkanContext& ctx, const PreparedScene& scene);

struct HeadlessResult {
    Rgba8Image picture;
    FrameInfo frame;
    Camera camera;
    double upload_ms = 0;
    uint64_t device_bytes = 0;      // ledger total while rendering
    uint64_t texture_bytes = 0;     // ledger total of volume textures
};

// The camera the scene's settings give for its bounds.
Camera scene_camera(const PreparedScene& scene);

// Upload, render once, read back.
HeadlessResult render_headless(VulkanContext& ctx, const PreparedScene& scene);

}  // namespace voltex

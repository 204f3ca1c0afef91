// Renderer: draws the view-aligned slices of a set of textured boxes into an offscreen colour
// target with fixed-function premultiplied "over" blending, back to front. The headless
// renderer reads the target back; the viewer blits it to the swapchain, so both show the
// same pixels.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/gpu_resources.h"
#include "render/camera.h"
#include "render/slice_geometry.h"
#include "util/png_io.h"

namespace voltex {

enum class FramebufferFormat { Rgba8, Rgba16f, Rgba32f };
const char* framebuffer_name(FramebufferFormat f);  // "rgba8", "rgba16f", "rgba32f"
std::optional<FramebufferFormat> parse_framebuffer(const std::string& s);
VkFormat vk_format(FramebufferFormat f);

struct TargetDesc {
    uint32_t width = 512, height = 512;
    FramebufferFormat format = FramebufferFormat::Rgba16f;
    glm::vec3 background{0.0f};
};

// One box to draw: a texture and where it sits in the world.
struct DrawBox {
    const GpuImage* texture = nullptr;
    SliceBox box;
};

struct FrameInfo {
    uint32_t planes = 0, polygons = 0, draw_calls = 0;
    double geometry_ms = 0;  // CPU time building slice polygons
    double gpu_ms = 0;       // submit to fence, headless only
};

class Renderer {
public:
    Renderer(VulkanContext& ctx, const TargetDesc& target);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    const TargetDesc& target() const { return target_; }
    VkImage target_image() const;

    // Replaces the boxes drawn (textures must outlive the renderer's use of them).
    void set_boxes(const std::vector<DrawBox>& boxes);

    // Records the render pass into `cb`. `step` is the slice spacing and `delta0` the
    // opacity reference length, both in world units. Leaves the target in
    // TRANSFER_SRC_OPTIMAL. The vertex buffer is written now, so the command buffer must be
    // submitted before the next record().
    FrameInfo record(VkCommandBuffer cb, const Camera& cam, glm::dvec3 scene_centre, double step,
                     double delta0);

    // record() + submit + wait.
    FrameInfo render(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0);

    // Copies the target to the host and converts it to 8 bits per channel (round to nearest).
    Rgba8Image read_back();
    // Same, without the conversion: linear float RGBA as stored in the target.
    std::vector<float> read_back_float();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    TargetDesc target_;
};

}  // namespace voltex

// Front-to-back compositing with early ray termination (render/render_modes.h, Compositing).
//
// The slices blend under the colour target; every few slices the pass ends and a full-screen
// pass reads the target's alpha and sets a stencil bit where it has reached the threshold.
// Later slices test the stencil before their fragment shader (the shader writes neither
// depth nor stencil, so the test runs early, on lavapipe as on GPUs): opaque pixels cost
// nothing more. At the end the background goes under everything.
//
// A frame:  begin(first) -> slices -> [refresh_mask -> slices]... -> finish(background)
// leaves the target in TRANSFER_SRC_OPTIMAL, as the back-to-front pass does.
#pragma once
#include <glm/glm.hpp>

#include "gpu/gpu_resources.h"
#include "render/render_target.h"
#include "render/slice_pipelines.h"

namespace voltex {

class EarlyTermination {
public:
    // `target` must have been made with SAMPLED usage (create_render_target does).
    EarlyTermination(VulkanContext& ctx, const RenderTarget& target);

    // The render pass slice pipelines are made for (colour + stencil; every pass begin()
    // opens is compatible with it).
    VkRenderPass slice_pass() const { return first_pass_; }

    // Opens the slice pass: clearing colour to transparent and the mask on the first call of
    // a frame, keeping both after a refresh.
    void begin(VkCommandBuffer cb, bool first);
    // Closes the slice pass and marks pixels whose alpha is >= `threshold`.
    void refresh_mask(VkCommandBuffer cb, float threshold);
    // Blends the background under the picture, closes the pass, and leaves the target ready
    // for a transfer.
    void finish(VkCommandBuffer cb, glm::vec3 background);

private:
    VulkanContext& ctx_;
    const RenderTarget& target_;
    GpuImage stencil_;
    UniqueRenderPass first_pass_, next_pass_, mask_pass_;
    UniqueFramebuffer slice_fb_, mask_fb_;
    UniqueSampler sampler_;
    SamplerSet samplers_;  // the colour target, for the mask pass
    UniquePipelineLayout mask_layout_, background_layout_;
    UniqueShaderModule vertex_, mask_fragment_, background_fragment_;
    UniquePipeline mask_pipeline_, background_pipeline_;
};

// The stencil format the mask uses on this device.
VkFormat termination_stencil_format(VulkanContext& ctx);

// Device bytes of the mask for a target of this size (for the memory report and budget).
uint64_t termination_mask_bytes(VulkanContext& ctx, uint32_t width, uint32_t height);

// Stencil state shared by the slice pipelines of the front-to-back pass: draw where the mask
// bit is clear, write nothing.
VkPipelineDepthStencilStateCreateInfo unmasked_stencil_test();

}  // namespace voltex

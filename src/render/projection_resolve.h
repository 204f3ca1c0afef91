// The second pass of the projection blend modes (MIP, MinIP, average): the slices have
// blended one scalar per pixel into an accumulation target; this pass maps it through the
// TF's colour or a window/level into the picture (shaders/resolve.frag).
#pragma once
#include <optional>

#include <glm/glm.hpp>

#include "classify/scalar_window.h"
#include "render/render_modes.h"
#include "render/render_target.h"
#include "render/slice_pipelines.h"
#include "render/tf_textures.h"

namespace voltex {

class ProjectionResolve {
public:
    // `accumulation`: sampled by the pass, in SHADER_READ_ONLY_OPTIMAL when it runs;
    // `output_pass`: the render pass of the picture's target.
    ProjectionResolve(VulkanContext& ctx, const RenderTarget& accumulation, VkRenderPass output_pass);

    // The TF table (of the volume projected) the colour comes from.
    void set_table(const TfTextures& tf);

    // Records the pass body (inside the output render pass). `window` converts a
    // window/level in data units into texture units.
    void record(VkCommandBuffer cb, uint32_t width, uint32_t height, BlendMode blend, glm::vec3 background,
                const std::optional<WindowLevel>& wl, const ScalarWindow& window);

private:
    VulkanContext& ctx_;
    VkImageView accumulation_;
    UniqueSampler nearest_, linear_;
    SamplerSet samplers_;  // the accumulation and the TF table
    UniquePipelineLayout layout_;
    UniqueShaderModule vertex_, fragment_;
    UniquePipeline pipeline_;
};

}  // namespace voltex

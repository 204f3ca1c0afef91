#include "render/projection_resolve.h"

#include "gpu/render_pass.h"
#include "shaders/resolve_frag.h"
#include "shaders/resolve_vert.h"

namespace voltex {
namespace {

struct ResolvePush {
    float background[4];  // rgb; a: 0 MIP, 1 MinIP, 2 average
    float window[4];      // low in texture units, 1 / width in texture units, 1 = window/level, 0
    float tables[4];      // 1-D table size
};

}  // namespace

ProjectionResolve::ProjectionResolve(VulkanContext& ctx, const RenderTarget& accumulation, VkRenderPass output_pass)
    : ctx_(ctx), accumulation_(accumulation.image.view) {
    VkDevice dev = ctx.device();
    nearest_ = make_sampler(dev, VK_FILTER_NEAREST);
    linear_ = make_sampler(dev, VK_FILTER_LINEAR);
    samplers_ = make_sampler_set(dev, 2);
    layout_ = make_pipeline_layout(dev, samplers_.layout, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(ResolvePush)});
    vertex_ = make_shader_module(dev, spv_resolve_vert, sizeof(spv_resolve_vert));
    fragment_ = make_shader_module(dev, spv_resolve_frag, sizeof(spv_resolve_frag));
    PipelineDesc d;
    d.layout = layout_;
    d.pass = output_pass;
    d.vertex = vertex_;
    d.fragment = fragment_;
    d.blend.blendEnable = VK_FALSE;
    d.blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                             VK_COLOR_COMPONENT_A_BIT;
    pipeline_ = make_pipeline(dev, d);
}

void ProjectionResolve::set_table(const TfTextures& tf) {
    write_sampler_set(ctx_.device(), samplers_.set,
                      {{nearest_, accumulation_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                       {linear_, tf.table.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}});
}

void ProjectionResolve::record(VkCommandBuffer cb, uint32_t width, uint32_t height, BlendMode blend,
                               glm::vec3 background, const std::optional<WindowLevel>& wl, const ScalarWindow& window) {
    ResolvePush pc{};
    pc.background[0] = background.r, pc.background[1] = background.g, pc.background[2] = background.b;
    pc.background[3] = blend == BlendMode::MinIp ? 1.0f : blend == BlendMode::Average ? 2.0f : 0.0f;
    if (wl) {
        // Data value v is texture value (v - lo) / (hi - lo).
        const double low = (wl->centre - wl->width / 2 - window.lo) / window.width();
        pc.window[0] = float(low);
        pc.window[1] = float(window.width() / wl->width);
        pc.window[2] = 1;
    }
    pc.tables[0] = float(kTfTableSize);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    set_full_viewport(cb, width, height);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &samplers_.set, 0, nullptr);
    vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(pc), &pc);
    vkCmdDraw(cb, 3, 1, 0, 0);
}

}  // namespace voltex

#include "render/projection_resolve.h"

#include <array>

#include "shaders/resolve_frag.h"
#include "shaders/resolve_vert.h"

namespace voltex {
namespace {

struct ResolvePush {
    float background[4];  // rgb; a: 0 MIP, 1 MinIP, 2 average
    float window[4];      // low in texture units, 1 / width in texture units, 1 = window/level, 0
    float tables[4];      // 1-D table size
};

UniqueSampler make_sampler(VkDevice dev, VkFilter filter) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = filter;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    VkSampler s = VK_NULL_HANDLE;
    vk_check(vkCreateSampler(dev, &si, nullptr, &s), "vkCreateSampler");
    return UniqueSampler(dev, s);
}

}  // namespace

ProjectionResolve::ProjectionResolve(VulkanContext& ctx, const RenderTarget& accumulation, VkRenderPass output_pass)
    : ctx_(ctx), accumulation_(accumulation.image.view) {
    VkDevice dev = ctx.device();
    nearest_ = make_sampler(dev, VK_FILTER_NEAREST);
    linear_ = make_sampler(dev, VK_FILTER_LINEAR);
    std::array<VkDescriptorSetLayoutBinding, 2> b{};
    for (uint32_t i = 0; i < 2; ++i) {
        b[i].binding = i;
        b[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        b[i].descriptorCount = 1;
        b[i].stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT;
    }
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = 2;
    li.pBindings = b.data();
    VkDescriptorSetLayout sl = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &sl), "vkCreateDescriptorSetLayout");
    set_layout_ = UniqueDescriptorSetLayout(dev, sl);
    layout_ = make_pipeline_layout(dev, set_layout_, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(ResolvePush)});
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

    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorPool(dev, &pi, nullptr, &pool), "vkCreateDescriptorPool");
    pool_ = UniqueDescriptorPool(dev, pool);
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool;
    ai.descriptorSetCount = 1;
    VkDescriptorSetLayout l = set_layout_;
    ai.pSetLayouts = &l;
    vk_check(vkAllocateDescriptorSets(dev, &ai, &set_), "vkAllocateDescriptorSets");
}

void ProjectionResolve::set_table(const TfTextures& tf) {
    VkDescriptorImageInfo images[2] = {
        {nearest_, accumulation_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {linear_, tf.table.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
    VkWriteDescriptorSet w[2]{};
    for (uint32_t i = 0; i < 2; ++i) {
        w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w[i].dstSet = set_;
        w[i].dstBinding = i;
        w[i].descriptorCount = 1;
        w[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[i].pImageInfo = &images[i];
    }
    vkUpdateDescriptorSets(ctx_.device(), 2, w, 0, nullptr);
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
    VkViewport viewport{0, 0, float(width), float(height), 0, 1};
    VkRect2D scissor{{0, 0}, {width, height}};
    vkCmdSetViewport(cb, 0, 1, &viewport);
    vkCmdSetScissor(cb, 0, 1, &scissor);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(pc), &pc);
    vkCmdDraw(cb, 3, 1, 0, 0);
}

}  // namespace voltex

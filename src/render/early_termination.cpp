#include "render/early_termination.h"

#include <array>

#include "gpu/render_pass.h"
#include "render/slice_pipelines.h"
#include "shaders/background_under_frag.h"
#include "shaders/resolve_vert.h"
#include "shaders/termination_mask_frag.h"

namespace voltex {
namespace {

bool has_depth(VkFormat f) { return f != VK_FORMAT_S8_UINT; }

VkImageAspectFlags stencil_aspect(VkFormat f) {
    return VK_IMAGE_ASPECT_STENCIL_BIT | (has_depth(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : 0);
}

ImageDesc stencil_desc(VkFormat f, uint32_t width, uint32_t height) {
    ImageDesc d;
    d.type = VK_IMAGE_TYPE_2D;
    d.format = f;
    d.extent = {width, height, 1};
    d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    d.aspect = stencil_aspect(f);
    return d;
}

// The slice pass: colour and stencil cleared (the first of a frame) or kept.
UniqueRenderPass make_slice_pass(VkDevice dev, VkFormat color, VkFormat stencil, bool first) {
    PassDesc d;
    d.format = color;
    d.load = first ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD;
    d.initial = first ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    d.final = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    d.stencil_format = stencil;
    d.stencil_load = d.load;
    d.stencil_initial = first ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    return make_render_pass(dev, d);
}

// The mask pass: the stencil alone, kept.
UniqueRenderPass make_mask_pass(VkDevice dev, VkFormat stencil) {
    PassDesc d;
    d.stencil_format = stencil;
    d.stencil_load = VK_ATTACHMENT_LOAD_OP_LOAD;
    d.stencil_initial = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    return make_render_pass(dev, d);
}

VkStencilOpState stencil_op(VkCompareOp compare, VkStencilOp pass, uint32_t write_mask, uint32_t reference) {
    VkStencilOpState s{};
    s.failOp = s.depthFailOp = VK_STENCIL_OP_KEEP;
    s.passOp = pass;
    s.compareOp = compare;
    s.compareMask = 1;
    s.writeMask = write_mask;
    s.reference = reference;
    return s;
}

constexpr VkPipelineStageFlags kFragmentTests =
    VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
constexpr VkAccessFlags kStencilAccess =
    VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;

}  // namespace

VkFormat termination_stencil_format(VulkanContext& ctx) {
    for (VkFormat f : {VK_FORMAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D32_SFLOAT_S8_UINT,
                       VK_FORMAT_D16_UNORM_S8_UINT}) {
        VkFormatProperties p{};
        vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), f, &p);
        if (p.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) return f;
    }
    throw Error("device " + ctx.device_name() + " has no stencil attachment format (front-to-back needs one; "
                "use --order back-to-front)");
}

uint64_t termination_mask_bytes(VulkanContext& ctx, uint32_t width, uint32_t height) {
    return image_requirements(ctx, stencil_desc(termination_stencil_format(ctx), width, height)).size;
}

VkPipelineDepthStencilStateCreateInfo unmasked_stencil_test() {
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.stencilTestEnable = VK_TRUE;
    ds.front = ds.back = stencil_op(VK_COMPARE_OP_EQUAL, VK_STENCIL_OP_KEEP, 0, 0);
    return ds;
}

EarlyTermination::EarlyTermination(VulkanContext& ctx, const RenderTarget& target) : ctx_(ctx), target_(target) {
    VkDevice dev = ctx.device();
    const VkFormat sf = termination_stencil_format(ctx);
    stencil_ = create_image(ctx, stencil_desc(sf, target.width, target.height), "early-termination mask",
                            MemoryKind::RenderTarget);
    first_pass_ = make_slice_pass(dev, target.image.desc.format, sf, true);
    next_pass_ = make_slice_pass(dev, target.image.desc.format, sf, false);
    mask_pass_ = make_mask_pass(dev, sf);
    slice_fb_ = make_framebuffer(dev, first_pass_, {target.image.view, stencil_.view}, target.width, target.height);
    mask_fb_ = make_framebuffer(dev, mask_pass_, {stencil_.view}, target.width, target.height);

    sampler_ = make_sampler(dev, VK_FILTER_NEAREST);
    samplers_ = make_sampler_set(dev, 1);
    write_sampler_set(dev, samplers_.set, {{sampler_, target.image.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}});

    vertex_ = make_shader_module(dev, spv_resolve_vert, sizeof(spv_resolve_vert));
    mask_fragment_ = make_shader_module(dev, spv_termination_mask_frag, sizeof(spv_termination_mask_frag));
    background_fragment_ = make_shader_module(dev, spv_background_under_frag, sizeof(spv_background_under_frag));
    mask_layout_ = make_pipeline_layout(dev, samplers_.layout, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16});
    background_layout_ = make_pipeline_layout(dev, VK_NULL_HANDLE, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16});

    // The mask: every surviving fragment sets the bit.
    VkPipelineDepthStencilStateCreateInfo set_bit{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    set_bit.stencilTestEnable = VK_TRUE;
    set_bit.front = set_bit.back = stencil_op(VK_COMPARE_OP_ALWAYS, VK_STENCIL_OP_REPLACE, 1, 1);
    PipelineDesc d;
    d.layout = mask_layout_;
    d.pass = mask_pass_;
    d.vertex = vertex_;
    d.fragment = mask_fragment_;
    d.color_attachments = 0;
    d.depth_stencil = &set_bit;
    mask_pipeline_ = make_pipeline(dev, d);

    // The background: under everything, masked or not.
    VkPipelineDepthStencilStateCreateInfo none{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    PipelineDesc bg;
    bg.layout = background_layout_;
    bg.pass = first_pass_;
    bg.vertex = vertex_;
    bg.fragment = background_fragment_;
    bg.depth_stencil = &none;
    bg.blend.blendEnable = VK_TRUE;
    bg.blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                              VK_COLOR_COMPONENT_A_BIT;
    bg.blend.srcColorBlendFactor = bg.blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
    bg.blend.dstColorBlendFactor = bg.blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    bg.blend.colorBlendOp = bg.blend.alphaBlendOp = VK_BLEND_OP_ADD;
    background_pipeline_ = make_pipeline(dev, bg);
}

void EarlyTermination::begin(VkCommandBuffer cb, bool first) {
    std::array<VkClearValue, 2> clear{};
    clear[0].color = {{0, 0, 0, 0}};
    clear[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = first ? first_pass_ : next_pass_;
    rb.framebuffer = slice_fb_;
    rb.renderArea = {{0, 0}, {target_.width, target_.height}};
    rb.clearValueCount = first ? 2 : 0;
    rb.pClearValues = clear.data();
    vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
    set_full_viewport(cb, target_.width, target_.height);
}

void EarlyTermination::refresh_mask(VkCommandBuffer cb, float threshold) {
    vkCmdEndRenderPass(cb);
    const VkImageAspectFlags sa = stencil_aspect(stencil_.desc.format);
    const VkImageLayout ds = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    // The slices' colour to the mask's sampler; the stencil stays an attachment.
    std::array<VkImageMemoryBarrier, 2> to_mask = {
        image_barrier(target_.image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                      VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_ACCESS_SHADER_READ_BIT),
        image_barrier(stencil_.image, sa, ds, ds, kStencilAccess, kStencilAccess)};
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | kFragmentTests,
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | kFragmentTests, 0, 0, nullptr, 0, nullptr,
                         uint32_t(to_mask.size()), to_mask.data());

    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = mask_pass_;
    rb.framebuffer = mask_fb_;
    rb.renderArea = {{0, 0}, {target_.width, target_.height}};
    vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
    set_full_viewport(cb, target_.width, target_.height);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, mask_pipeline_);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, mask_layout_, 0, 1, &samplers_.set, 0, nullptr);
    const float push[4] = {threshold, 0, 0, 0};
    vkCmdPushConstants(cb, mask_layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), push);
    vkCmdDraw(cb, 3, 1, 0, 0);
    vkCmdEndRenderPass(cb);

    // Back to slices: colour blended again, the new mask tested.
    std::array<VkImageMemoryBarrier, 2> to_slices = {
        image_barrier(target_.image.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_ACCESS_SHADER_READ_BIT,
                      VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT),
        image_barrier(stencil_.image, sa, ds, ds, kStencilAccess, kStencilAccess)};
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | kFragmentTests,
                         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | kFragmentTests, 0, 0, nullptr, 0, nullptr,
                         uint32_t(to_slices.size()), to_slices.data());
}

void EarlyTermination::finish(VkCommandBuffer cb, glm::vec3 background) {
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, background_pipeline_);
    const float push[4] = {background.r, background.g, background.b, 1.0f};
    vkCmdPushConstants(cb, background_layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), push);
    vkCmdDraw(cb, 3, 1, 0, 0);
    vkCmdEndRenderPass(cb);
    transition_image(cb, target_.image.image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
}

}  // namespace voltex

#include "gpu/render_pass.h"

#include <vector>

namespace voltex {

UniqueRenderPass make_render_pass(VkDevice dev, const PassDesc& d) {
    std::vector<VkAttachmentDescription> att;
    VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference stencil_ref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    if (d.format != VK_FORMAT_UNDEFINED) {
        VkAttachmentDescription a{};
        a.format = d.format;
        a.samples = VK_SAMPLE_COUNT_1_BIT;
        a.loadOp = d.load;
        a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        a.initialLayout = d.initial;
        a.finalLayout = d.final;
        color_ref.attachment = uint32_t(att.size());
        att.push_back(a);
        sub.colorAttachmentCount = 1;
        sub.pColorAttachments = &color_ref;
    }
    if (d.stencil_format != VK_FORMAT_UNDEFINED) {
        VkAttachmentDescription a{};
        a.format = d.stencil_format;
        a.samples = VK_SAMPLE_COUNT_1_BIT;
        a.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;  // no depth is used
        a.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        a.stencilLoadOp = d.stencil_load;
        a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_STORE;
        a.initialLayout = d.stencil_initial;
        a.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
        stencil_ref.attachment = uint32_t(att.size());
        att.push_back(a);
        sub.pDepthStencilAttachment = &stencil_ref;
    }
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = uint32_t(att.size());
    ci.pAttachments = att.data();
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = d.dependency.srcStageMask != 0 ? 1 : 0;
    ci.pDependencies = &d.dependency;
    VkRenderPass rp = VK_NULL_HANDLE;
    vk_check(vkCreateRenderPass(dev, &ci, nullptr, &rp), "vkCreateRenderPass");
    return UniqueRenderPass(dev, rp);
}

UniqueFramebuffer make_framebuffer(VkDevice dev, VkRenderPass pass, std::initializer_list<VkImageView> views,
                                   uint32_t width, uint32_t height) {
    VkFramebufferCreateInfo ci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    ci.renderPass = pass;
    ci.attachmentCount = uint32_t(views.size());
    ci.pAttachments = views.begin();
    ci.width = width;
    ci.height = height;
    ci.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    vk_check(vkCreateFramebuffer(dev, &ci, nullptr, &fb), "vkCreateFramebuffer");
    return UniqueFramebuffer(dev, fb);
}

void set_full_viewport(VkCommandBuffer cb, uint32_t width, uint32_t height) {
    VkViewport viewport{0, 0, float(width), float(height), 0, 1};
    VkRect2D scissor{{0, 0}, {width, height}};
    vkCmdSetViewport(cb, 0, 1, &viewport);
    vkCmdSetScissor(cb, 0, 1, &scissor);
}

}  // namespace voltex

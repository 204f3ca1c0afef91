#include "gpu/render_pass.h"

namespace voltex {

UniqueRenderPass make_color_pass(VkDevice dev, const ColorPassDesc& d) {
    VkAttachmentDescription att{};
    att.format = d.format;
    att.samples = VK_SAMPLE_COUNT_1_BIT;
    att.loadOp = d.load;
    att.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att.initialLayout = d.initial;
    att.finalLayout = d.final;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 1;
    ci.pAttachments = &att;
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = 1;
    ci.pDependencies = &d.dependency;
    VkRenderPass rp = VK_NULL_HANDLE;
    vk_check(vkCreateRenderPass(dev, &ci, nullptr, &rp), "vkCreateRenderPass");
    return UniqueRenderPass(dev, rp);
}

}  // namespace voltex

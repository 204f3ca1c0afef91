// Render passes of one subpass, their framebuffers, and the viewport every pass here sets:
// the slice renderer (into its offscreen target, with the early-termination stencil mask or
// into the mask alone) and the viewer's UI overlay (onto the swapchain image) differ only in
// the attachments, load ops, layouts and the one dependency.
#pragma once
#include <initializer_list>

#include "gpu/vk_handles.h"

namespace voltex {

struct PassDesc {
    // The colour attachment (attachment 0); VK_FORMAT_UNDEFINED: none.
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_CLEAR;
    VkImageLayout initial = VK_IMAGE_LAYOUT_UNDEFINED, final = VK_IMAGE_LAYOUT_UNDEFINED;
    // A stencil attachment after the colour one (its depth, if the format has one, unused);
    // VK_FORMAT_UNDEFINED: none. It ends in DEPTH_STENCIL_ATTACHMENT_OPTIMAL.
    VkFormat stencil_format = VK_FORMAT_UNDEFINED;
    VkAttachmentLoadOp stencil_load = VK_ATTACHMENT_LOAD_OP_CLEAR;
    VkImageLayout stencil_initial = VK_IMAGE_LAYOUT_UNDEFINED;
    // The synchronisation with what comes before or after; none where srcStageMask is 0.
    VkSubpassDependency dependency{};
};

UniqueRenderPass make_render_pass(VkDevice dev, const PassDesc& d);

// A framebuffer of `views` (in the pass's attachment order) for `pass`.
UniqueFramebuffer make_framebuffer(VkDevice dev, VkRenderPass pass, std::initializer_list<VkImageView> views,
                                   uint32_t width, uint32_t height);

// Viewport and scissor over the whole of a width x height target (both are dynamic state).
void set_full_viewport(VkCommandBuffer cb, uint32_t width, uint32_t height);

}  // namespace voltex

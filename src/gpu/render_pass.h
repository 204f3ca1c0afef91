// A render pass of one colour attachment and one subpass: what both the slice renderer (into
// its offscreen target) and the viewer's UI overlay (onto the swapchain image) need; they
// differ only in the load op, the layouts and the one dependency.
#pragma once
#include "gpu/vk_handles.h"

namespace voltex {

struct ColorPassDesc {
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_CLEAR;
    VkImageLayout initial = VK_IMAGE_LAYOUT_UNDEFINED, final = VK_IMAGE_LAYOUT_UNDEFINED;
    VkSubpassDependency dependency{};  // the synchronisation with what comes before or after
};

UniqueRenderPass make_color_pass(VkDevice dev, const ColorPassDesc& d);

}  // namespace voltex

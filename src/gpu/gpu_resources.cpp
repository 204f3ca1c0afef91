#include "gpu/gpu_resources.h"

namespace voltex {

GpuBuffer create_buffer(VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                        bool host_visible, std::string purpose, MemoryKind kind) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = size;
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer raw = VK_NULL_HANDLE;
    vk_check(vkCreateBuffer(ctx.device(), &bi, nullptr, &raw), "vkCreateBuffer");
    GpuBuffer b;
    b.buffer = UniqueBuffer(ctx.device(), raw);
    b.size = size;
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device(), raw, &req);
    VkMemoryPropertyFlags props = host_visible
        ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
        : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    b.memory = ctx.allocate(req, props, std::move(purpose), kind, host_visible);
    vk_check(vkBindBufferMemory(ctx.device(), raw, b.memory.get(), 0), "vkBindBufferMemory");
    return b;
}

namespace {

VkImage make_image(VulkanContext& ctx, const ImageDesc& d) {
    VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ii.imageType = d.type;
    ii.format = d.format;
    ii.extent = d.extent;
    ii.mipLevels = 1;
    ii.arrayLayers = 1;
    ii.samples = VK_SAMPLE_COUNT_1_BIT;
    ii.tiling = VK_IMAGE_TILING_OPTIMAL;
    ii.usage = d.usage;
    ii.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkImage raw = VK_NULL_HANDLE;
    vk_check(vkCreateImage(ctx.device(), &ii, nullptr, &raw), "vkCreateImage");
    return raw;
}

}  // namespace

GpuImage create_image(VulkanContext& ctx, const ImageDesc& desc, std::string purpose,
                      MemoryKind kind) {
    GpuImage img;
    img.desc = desc;
    img.image = UniqueImage(ctx.device(), make_image(ctx, desc));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device(), img.image, &req);
    img.bytes = req.size;
    img.memory = ctx.allocate(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, std::move(purpose), kind);
    vk_check(vkBindImageMemory(ctx.device(), img.image, img.memory.get(), 0), "vkBindImageMemory");

    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img.image;
    vi.viewType = desc.type == VK_IMAGE_TYPE_3D   ? VK_IMAGE_VIEW_TYPE_3D
                  : desc.type == VK_IMAGE_TYPE_1D ? VK_IMAGE_VIEW_TYPE_1D
                                                  : VK_IMAGE_VIEW_TYPE_2D;
    vi.format = desc.format;
    vi.subresourceRange = {desc.aspect, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    vk_check(vkCreateImageView(ctx.device(), &vi, nullptr, &view), "vkCreateImageView");
    img.view = UniqueImageView(ctx.device(), view);
    return img;
}

VkMemoryRequirements image_requirements(VulkanContext& ctx, const ImageDesc& desc) {
    UniqueImage img(ctx.device(), make_image(ctx, desc));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device(), img, &req);
    return req;
}

VkImageMemoryBarrier image_barrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                   VkAccessFlags src_access, VkAccessFlags dst_access) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.oldLayout = from;
    b.newLayout = to;
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, 1};
    return b;
}

void transition_image(VkCommandBuffer cb, VkImage image, VkImageLayout from, VkImageLayout to,
                      VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                      VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    const VkImageMemoryBarrier b = image_barrier(image, VK_IMAGE_ASPECT_COLOR_BIT, from, to, src_access, dst_access);
    vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

void transfer_to_host_barrier(VkCommandBuffer cb, VkBuffer buffer) {
    VkBufferMemoryBarrier b{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.buffer = buffer;
    b.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &b, 0,
                         nullptr);
}

}  // namespace voltex

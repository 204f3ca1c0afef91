// Buffers and images with their memory, allocated through the context's ledger.
#pragma once
#include <string>

#include "gpu/vulkan_context.h"

namespace voltex {

struct GpuBuffer {
    UniqueBuffer buffer;
    DeviceMemory memory;
    VkDeviceSize size = 0;
    void* mapped() const { return memory.mapped(); }
};

// host_visible: HOST_VISIBLE | HOST_COHERENT and mapped; otherwise DEVICE_LOCAL.
GpuBuffer create_buffer(VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                        bool host_visible, std::string purpose, MemoryKind kind);

struct ImageDesc {
    VkImageType type = VK_IMAGE_TYPE_2D;
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkExtent3D extent{1, 1, 1};
    VkImageUsageFlags usage = 0;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;  // of the view
};

struct GpuImage {
    UniqueImage image;
    DeviceMemory memory;
    UniqueImageView view;
    ImageDesc desc;
    VkDeviceSize bytes = 0;  // VkMemoryRequirements::size
};

GpuImage create_image(VulkanContext& ctx, const ImageDesc& desc, std::string purpose,
                      MemoryKind kind);

// What an image would take, without allocating it: creates the VkImage, asks for its
// requirements, destroys it. Used by `voltex memory` and the budget check.
VkMemoryRequirements image_requirements(VulkanContext& ctx, const ImageDesc& desc);

// A barrier over all of `image` (one mip level, one layer) of `aspect`, for
// vkCmdPipelineBarrier calls that carry several.
VkImageMemoryBarrier image_barrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                   VkAccessFlags src_access, VkAccessFlags dst_access);

// Records a layout transition of all of `image` (one mip level, one layer, colour aspect).
void transition_image(VkCommandBuffer cb, VkImage image, VkImageLayout from, VkImageLayout to,
                      VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                      VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

// Records a barrier that makes transfer writes to `buffer` (a readback) visible to the host.
void transfer_to_host_barrier(VkCommandBuffer cb, VkBuffer buffer);

}  // namespace voltex

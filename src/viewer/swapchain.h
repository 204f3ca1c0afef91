// The swapchain of the viewer's window: FIFO presentation (vsync), a UNORM format so the
// renderer's values reach the screen without an sRGB encode (the same bytes `voltex render`
// writes), and images that can be blitted to and read back for screenshots.
#pragma once
#include <vector>

#include "gpu/vulkan_context.h"

namespace voltex {

using UniqueSwapchain = DeviceHandle<VkSwapchainKHR, vkDestroySwapchainKHR>;

struct Swapchain {
    UniqueSwapchain handle;
    VkSurfaceFormatKHR format{};
    VkExtent2D extent{};
    uint32_t min_image_count = 0;
    std::vector<VkImage> images;           // owned by the swapchain itself
    std::vector<UniqueImageView> views;    // one per image, for the overlay framebuffers
    bool can_read_back = false;            // images allow TRANSFER_SRC (screenshots)
};

// Whether the context's one queue family can present to `surface`.
bool queue_can_present(const VulkanContext& ctx, VkSurfaceKHR surface);

// B8G8R8A8_UNORM or R8G8B8A8_UNORM when offered; otherwise the first format (and a note on
// stderr, since the picture then differs from `voltex render`).
VkSurfaceFormatKHR choose_surface_format(VkPhysicalDevice physical, VkSurfaceKHR surface);

// The extent a swapchain would get now: the surface's own, or `framebuffer` clamped to the
// surface limits when the surface leaves it to the application. 0x0 while minimised.
VkExtent2D surface_extent(VkPhysicalDevice physical, VkSurfaceKHR surface, VkExtent2D framebuffer);

// `old` is handed to the driver so that it can reuse resources; the caller frees it after.
Swapchain create_swapchain(VulkanContext& ctx, VkSurfaceKHR surface, VkSurfaceFormatKHR format,
                           VkExtent2D extent, VkSwapchainKHR old = VK_NULL_HANDLE);

}  // namespace voltex

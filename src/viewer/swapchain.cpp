#include "viewer/swapchain.h"

#include <algorithm>
#include <iostream>
#include <vector>

namespace voltex {

bool queue_can_present(const VulkanContext& ctx, VkSurfaceKHR surface) {
    VkBool32 ok = VK_FALSE;
    vk_check(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physical_device(), ctx.queue_family(), surface, &ok),
             "vkGetPhysicalDeviceSurfaceSupportKHR");
    return ok == VK_TRUE;
}

VkSurfaceFormatKHR choose_surface_format(VkPhysicalDevice physical, VkSurfaceKHR surface) {
    uint32_t n = 0;
    vk_check(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, nullptr),
             "vkGetPhysicalDeviceSurfaceFormatsKHR");
    std::vector<VkSurfaceFormatKHR> formats(n);
    vk_check(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, formats.data()),
             "vkGetPhysicalDeviceSurfaceFormatsKHR");
    if (formats.empty()) throw Error("view: the window surface offers no formats");
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
        for (const auto& f : formats)
            if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
    std::cerr << "voltex: view: the window offers no 8-bit UNORM format; colours on screen will "
                 "differ from 'voltex render'\n";
    return formats.front();
}

VkExtent2D surface_extent(VkPhysicalDevice physical, VkSurfaceKHR surface, VkExtent2D framebuffer) {
    VkSurfaceCapabilitiesKHR caps;
    vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface, &caps),
             "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    if (caps.currentExtent.width != UINT32_MAX) return caps.currentExtent;
    return {std::clamp(framebuffer.width, caps.minImageExtent.width, caps.maxImageExtent.width),
            std::clamp(framebuffer.height, caps.minImageExtent.height, caps.maxImageExtent.height)};
}

Swapchain create_swapchain(VulkanContext& ctx, VkSurfaceKHR surface, VkSurfaceFormatKHR format,
                           VkExtent2D extent, VkSwapchainKHR old) {
    const VkDevice dev = ctx.device();
    VkSurfaceCapabilitiesKHR caps;
    vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physical_device(), surface, &caps),
             "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    const VkImageUsageFlags need = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    if ((caps.supportedUsageFlags & need) != need)
        throw Error("view: the window's swapchain images cannot be blitted to and drawn on");

    Swapchain sc;
    sc.format = format;
    sc.extent = extent;
    sc.can_read_back = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
    // One more than the minimum, so that acquiring never waits for the driver's own use.
    sc.min_image_count = caps.minImageCount + 1;
    if (caps.maxImageCount > 0) sc.min_image_count = std::min(sc.min_image_count, caps.maxImageCount);
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
        for (auto a : {VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR, VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR,
                       VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
            if (caps.supportedCompositeAlpha & a) {
                alpha = a;
                break;
            }

    VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    ci.surface = surface;
    ci.minImageCount = sc.min_image_count;
    ci.imageFormat = format.format;
    ci.imageColorSpace = format.colorSpace;
    ci.imageExtent = extent;
    ci.imageArrayLayers = 1;
    ci.imageUsage = need | (sc.can_read_back ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = caps.currentTransform;
    ci.compositeAlpha = alpha;
    // Mailbox where offered: no tearing, and a present never waits for the display, so the
    // loop goes straight on to the next render. FIFO (vsync) is the one mode every driver
    // must offer, and what is left.
    ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;
    uint32_t modes = 0;
    vk_check(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physical_device(), surface, &modes, nullptr),
             "vkGetPhysicalDeviceSurfacePresentModesKHR");
    std::vector<VkPresentModeKHR> offered(modes);
    vk_check(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physical_device(), surface, &modes, offered.data()),
             "vkGetPhysicalDeviceSurfacePresentModesKHR");
    if (std::find(offered.begin(), offered.end(), VK_PRESENT_MODE_MAILBOX_KHR) != offered.end())
        ci.presentMode = VK_PRESENT_MODE_MAILBOX_KHR;
    ci.clipped = VK_TRUE;
    ci.oldSwapchain = old;
    VkSwapchainKHR handle = VK_NULL_HANDLE;
    vk_check(vkCreateSwapchainKHR(dev, &ci, nullptr, &handle), "vkCreateSwapchainKHR");
    sc.handle = UniqueSwapchain(dev, handle);

    uint32_t n = 0;
    vk_check(vkGetSwapchainImagesKHR(dev, handle, &n, nullptr), "vkGetSwapchainImagesKHR");
    sc.images.resize(n);
    vk_check(vkGetSwapchainImagesKHR(dev, handle, &n, sc.images.data()), "vkGetSwapchainImagesKHR");
    for (VkImage image : sc.images) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = image;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format.format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view = VK_NULL_HANDLE;
        vk_check(vkCreateImageView(dev, &vi, nullptr, &view), "vkCreateImageView");
        sc.views.emplace_back(dev, view);
    }
    return sc;
}

}  // namespace voltex

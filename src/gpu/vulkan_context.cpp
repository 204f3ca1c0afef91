#include "gpu/vulkan_context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "gpu/device_choice.h"
#include "gpu/vulkan_instance.h"

namespace voltex {

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                              VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
    static_cast<ValidationLog*>(user)->report(data->pMessage ? data->pMessage : "");
    return VK_FALSE;
}

bool env_flag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

// The plan of ContextOptions with VOLTEX_FAULT's points laid over it.
FaultPlan merged_fault_plan(const FaultPlan& options) {
    FaultPlan plan = options, env = fault_plan_from_environment();
    for (std::size_t i = 0; i < kFaultPointCount; ++i)
        if (env.nth[i]) plan.nth[i] = env.nth[i];
    return plan;
}

}  // namespace

VulkanContext::VulkanContext(const ContextOptions& options)
    : log_(options.validation_log ? options.validation_log : std::make_shared<ValidationLog>(!options.quiet)),
      faults_(merged_fault_plan(options.faults)) {
    validation_ = options.validation || env_flag("VOLTEX_VALIDATION");
    instance_ = create_instance(options.instance_extensions, validation_);
    try {
        if (validation_) messenger_ = create_debug_messenger(instance_, debug_callback, log_.get());
        physical_ = pick_device(instance_, options.device);
        vkGetPhysicalDeviceProperties(physical_, &properties_);
        vkGetPhysicalDeviceMemoryProperties(physical_, &memory_properties_);
        queue_family_ = uint32_t(graphics_queue_family(physical_));

        float priority = 1.0f;
        VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        qi.queueFamilyIndex = queue_family_;
        qi.queueCount = 1;
        qi.pQueuePriorities = &priority;
        VkPhysicalDeviceFeatures supported{}, features{};
        vkGetPhysicalDeviceFeatures(physical_, &supported);
        features.textureCompressionBC = supported.textureCompressionBC;
        // Tests count the fragments the early-termination mask lets through.
        features.occlusionQueryPrecise = supported.occlusionQueryPrecise;
        std::vector<const char*> dev_exts;
        if (options.swapchain) dev_exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
        VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        di.queueCreateInfoCount = 1;
        di.pQueueCreateInfos = &qi;
        di.pEnabledFeatures = &features;
        di.enabledExtensionCount = uint32_t(dev_exts.size());
        di.ppEnabledExtensionNames = dev_exts.data();
        vk_check(vkCreateDevice(physical_, &di, nullptr, &device_), "vkCreateDevice");
        vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

        VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pi.queueFamilyIndex = queue_family_;
        vk_check(vkCreateCommandPool(device_, &pi, nullptr, &command_pool_), "vkCreateCommandPool");
    } catch (...) {
        destroy();
        throw;
    }
}

VulkanContext::~VulkanContext() { destroy(); }

void VulkanContext::destroy() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) destroy_debug_messenger(instance_, messenger_);
    if (instance_) vkDestroyInstance(instance_, nullptr);
    device_ = VK_NULL_HANDLE;
    command_pool_ = VK_NULL_HANDLE;
    messenger_ = VK_NULL_HANDLE;
    instance_ = VK_NULL_HANDLE;
}

uint64_t VulkanContext::device_heap_bytes() const {
    uint64_t best = 0;
    for (uint32_t i = 0; i < memory_properties_.memoryHeapCount; ++i)
        if (memory_properties_.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            best = std::max<uint64_t>(best, memory_properties_.memoryHeaps[i].size);
    return best;
}

uint32_t VulkanContext::max_image_dim_3d() const {
    uint32_t m = properties_.limits.maxImageDimension3D;
    for (VkFormat f : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_BC3_UNORM_BLOCK}) {
        VkImageFormatProperties ip;
        if (vkGetPhysicalDeviceImageFormatProperties(physical_, f, VK_IMAGE_TYPE_3D, VK_IMAGE_TILING_OPTIMAL,
                                                     VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 0,
                                                     &ip) == VK_SUCCESS)
            m = std::min({m, ip.maxExtent.width, ip.maxExtent.height, ip.maxExtent.depth});
    }
    return m;
}

bool VulkanContext::supports_sampled_3d(VkFormat format, VkExtent3D extent) const {
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(physical_, format, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT))
        return false;
    VkImageFormatProperties ip;
    VkResult r = vkGetPhysicalDeviceImageFormatProperties(
        physical_, format, VK_IMAGE_TYPE_3D, VK_IMAGE_TILING_OPTIMAL,
        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 0, &ip);
    if (r != VK_SUCCESS) return false;
    return extent.width <= ip.maxExtent.width && extent.height <= ip.maxExtent.height &&
           extent.depth <= ip.maxExtent.depth;
}

}  // namespace voltex

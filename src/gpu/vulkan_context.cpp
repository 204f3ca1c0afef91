#include "gpu/vulkan_context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>

namespace voltex {

const char* vk_result_name(VkResult r) {
    switch (r) {
        case VK_SUCCESS: return "VK_SUCCESS";
        case VK_NOT_READY: return "VK_NOT_READY";
        case VK_TIMEOUT: return "VK_TIMEOUT";
        case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
        case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
        case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
        case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
        case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
        case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
        case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
        case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
        case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
        case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
        case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
        case VK_SUBOPTIMAL_KHR: return "VK_SUBOPTIMAL_KHR";
        case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
        default: return "VkResult error";
    }
}

void vk_check(VkResult r, const char* what) {
    if (r != VK_SUCCESS)
        throw Error(std::string("Vulkan: ") + what + " failed: " + vk_result_name(r) + " (" +
                    std::to_string(int(r)) + ")");
}

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                              VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
    static_cast<VulkanContext*>(user)->report_validation(data->pMessage ? data->pMessage : "");
    return VK_FALSE;
}

bool env_flag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

bool has_layer(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    return std::any_of(layers.begin(), layers.end(),
                       [&](auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

VkInstance create_instance(const std::vector<std::string>& extra, bool validation) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "voltex";
    app.pEngineName = "voltex";
    app.apiVersion = VK_API_VERSION_1_1;
    std::vector<const char*> exts;
    for (auto& e : extra) exts.push_back(e.c_str());
    const char* layer = "VK_LAYER_KHRONOS_validation";
    if (validation) {
        if (!has_layer(layer))
            throw Error("Vulkan: validation requested but VK_LAYER_KHRONOS_validation is not "
                        "installed (apt-get install vulkan-validationlayers)");
        exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    ci.enabledExtensionCount = uint32_t(exts.size());
    ci.ppEnabledExtensionNames = exts.data();
    ci.enabledLayerCount = validation ? 1 : 0;
    ci.ppEnabledLayerNames = &layer;
    VkInstance instance = VK_NULL_HANDLE;
    VkResult r = vkCreateInstance(&ci, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw Error("Vulkan: no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)");
    vk_check(r, "vkCreateInstance");
    return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devs(n);
    vkEnumeratePhysicalDevices(instance, &n, devs.data());
    return devs;
}

int graphics_queue_family(VkPhysicalDevice pd) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> fams(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, fams.data());
    for (uint32_t i = 0; i < n; ++i)
        if (fams[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) return int(i);
    return -1;
}

VkPhysicalDevice pick_device(VkInstance instance, const std::string& want) {
    auto devs = physical_devices(instance);
    std::vector<VkPhysicalDevice> usable;
    std::string names;
    for (auto d : devs) {
        if (graphics_queue_family(d) < 0) continue;
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        names += (names.empty() ? "" : ", ") + std::to_string(usable.size()) + ": " + p.deviceName;
        usable.push_back(d);
    }
    if (usable.empty()) throw Error("Vulkan: no device with a graphics queue");
    if (want.empty()) return usable[0];
    bool numeric = !want.empty() && std::all_of(want.begin(), want.end(), ::isdigit);
    if (numeric) {
        std::size_t i = std::stoul(want);
        if (i < usable.size()) return usable[i];
    } else {
        for (auto d : usable) {
            VkPhysicalDeviceProperties p;
            vkGetPhysicalDeviceProperties(d, &p);
            if (std::string(p.deviceName).find(want) != std::string::npos) return d;
        }
    }
    throw Error("--device: no Vulkan device matches '" + want + "' (have " + names + ")");
}

}  // namespace

DeviceMemory& DeviceMemory::operator=(DeviceMemory&& o) noexcept {
    if (this != &o) {
        reset();
        ctx_ = o.ctx_;
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        ledger_id_ = std::exchange(o.ledger_id_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
    }
    return *this;
}

void DeviceMemory::reset() {
    if (memory_ != VK_NULL_HANDLE) {
        if (mapped_) vkUnmapMemory(ctx_->device(), memory_);
        vkFreeMemory(ctx_->device(), memory_, nullptr);
        ctx_->ledger().remove(ledger_id_);
    }
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
}

VulkanContext::VulkanContext(const ContextOptions& options) {
    validation_ = options.validation || env_flag("VOLTEX_VALIDATION");
    quiet_ = options.quiet;
    instance_ = create_instance(options.instance_extensions, validation_);
    try {
        if (validation_) {
            VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
            mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
            mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                             VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                             VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
            mi.pfnUserCallback = debug_callback;
            mi.pUserData = this;
            auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
            if (!create) throw Error("Vulkan: vkCreateDebugUtilsMessengerEXT is missing");
            vk_check(create(instance_, &mi, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
        }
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
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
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

uint32_t VulkanContext::find_memory_type(uint32_t bits, VkMemoryPropertyFlags props) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_properties_.memoryTypes[i].propertyFlags & props) == props)
            return i;
    throw Error("Vulkan: no memory type with the required properties");
}

DeviceMemory VulkanContext::allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags props,
                                     std::string purpose, MemoryKind kind, bool map) {
    uint32_t type = find_memory_type(req.memoryTypeBits, props);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = type;
    VkDeviceMemory mem = VK_NULL_HANDLE;
    VkResult r = vkAllocateMemory(device_, &ai, nullptr, &mem);
    if (r != VK_SUCCESS)
        throw Error("Vulkan: allocating " + std::to_string(req.size) + " bytes for " + purpose +
                    " failed: " + vk_result_name(r));
    void* mapped = nullptr;
    if (map) {
        r = vkMapMemory(device_, mem, 0, VK_WHOLE_SIZE, 0, &mapped);
        if (r != VK_SUCCESS) {
            vkFreeMemory(device_, mem, nullptr);
            vk_check(r, "vkMapMemory");
        }
    }
    uint64_t id = ledger_.add(std::move(purpose), kind, req.size,
                              memory_properties_.memoryTypes[type].heapIndex);
    return DeviceMemory(this, mem, id, mapped);
}

void VulkanContext::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = command_pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cb = VK_NULL_HANDLE;
    vk_check(vkAllocateCommandBuffers(device_, &ai, &cb), "vkAllocateCommandBuffers");
    struct Free {
        VkDevice d; VkCommandPool p; VkCommandBuffer c;
        ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
    } guard{device_, command_pool_, cb};
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk_check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
    record(cb);
    vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence_raw = VK_NULL_HANDLE;
    vk_check(vkCreateFence(device_, &fi, nullptr, &fence_raw), "vkCreateFence");
    UniqueFence fence(device_, fence_raw);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb;
    vk_check(vkQueueSubmit(queue_, 1, &si, fence), "vkQueueSubmit");
    vk_check(vkWaitForFences(device_, 1, &fence_raw, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

void VulkanContext::report_validation(const std::string& message) {
    std::lock_guard lock(messages_mutex_);
    messages_.push_back(message);
    if (!quiet_) std::cerr << "voltex: Vulkan validation: " << message << "\n";
}

std::size_t VulkanContext::validation_message_count() const {
    std::lock_guard lock(messages_mutex_);
    return messages_.size();
}

std::vector<std::string> VulkanContext::validation_messages() const {
    std::lock_guard lock(messages_mutex_);
    return messages_;
}

std::vector<std::string> list_vulkan_devices() {
    VkInstance instance = create_instance({}, false);
    std::vector<std::string> out;
    for (auto d : physical_devices(instance)) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        out.push_back(p.deviceName);
    }
    vkDestroyInstance(instance, nullptr);
    return out;
}

}  // namespace voltex

#include "gpu/vulkan_instance.h"

#include <algorithm>
#include <cstring>

#include "gpu/vk_handles.h"
#include "util/error.h"

namespace voltex {
namespace {

bool has_layer(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    return std::any_of(layers.begin(), layers.end(),
                       [&](auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

}  // namespace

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

VkDebugUtilsMessengerEXT create_debug_messenger(VkInstance instance, PFN_vkDebugUtilsMessengerCallbackEXT callback,
                                                void* user) {
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = callback;
    mi.pUserData = user;
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw Error("Vulkan: vkCreateDebugUtilsMessengerEXT is missing");
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    vk_check(create(instance, &mi, nullptr, &messenger), "vkCreateDebugUtilsMessengerEXT");
    return messenger;
}

void destroy_debug_messenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance, messenger, nullptr);
}

}  // namespace voltex

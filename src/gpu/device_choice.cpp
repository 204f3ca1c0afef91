#include "gpu/device_choice.h"

#include <algorithm>
#include <cctype>

#include "gpu/vulkan_instance.h"
#include "util/error.h"

namespace voltex {
namespace {

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devs(n);
    vkEnumeratePhysicalDevices(instance, &n, devs.data());
    return devs;
}

}  // namespace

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
    bool numeric = !want.empty() && std::all_of(want.begin(), want.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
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

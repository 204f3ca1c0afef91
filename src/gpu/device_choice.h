// Which physical device and queue family voltex uses: `--device` by index or name substring,
// else the first device with a graphics queue.
#pragma once
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace voltex {

// The index of the first queue family with graphics, or -1.
int graphics_queue_family(VkPhysicalDevice device);

// The device `want` names (an index among the usable devices, or a substring of a name);
// empty: the first usable one. Throws voltex::Error listing the devices when none matches.
VkPhysicalDevice pick_device(VkInstance instance, const std::string& want);

// Names of the Vulkan devices present, for `--device` errors and `voltex info`.
std::vector<std::string> list_vulkan_devices();

}  // namespace voltex

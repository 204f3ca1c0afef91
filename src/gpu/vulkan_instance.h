// The Vulkan instance: the loader's entry, with the Khronos validation layer and a debug
// messenger when validation is on (gpu/vulkan_context.h says what is done with the messages).
#pragma once
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace voltex {

// An instance with `extensions` (e.g. the window system's), and the validation layer and
// VK_EXT_debug_utils when `validation`. Throws voltex::Error with what to install when the
// driver or the layer is missing.
VkInstance create_instance(const std::vector<std::string>& extensions, bool validation);

// A messenger that passes warnings and errors of every type to `callback` with `user`.
VkDebugUtilsMessengerEXT create_debug_messenger(VkInstance instance, PFN_vkDebugUtilsMessengerCallbackEXT callback,
                                                void* user);
void destroy_debug_messenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger);

}  // namespace voltex

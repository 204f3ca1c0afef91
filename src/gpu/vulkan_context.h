// VulkanContext: instance, one physical device, one graphics queue, a command pool, and the
// memory ledger every allocation goes through. Headless rendering and the viewer share it;
// the viewer passes the instance extensions its window system needs.
//
// Validation: with ContextOptions::validation (or VOLTEX_VALIDATION=1 in the environment)
// the Khronos validation layer is enabled and every warning or error it reports is counted
// and kept, so tests can fail on any message.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/memory_ledger.h"
#include "gpu/vk_handles.h"

namespace voltex {

struct ContextOptions {
    bool validation = false;               // also on when VOLTEX_VALIDATION=1
    std::string device;                    // index or name substring; empty = first
    std::vector<std::string> instance_extensions;  // e.g. from glfwGetRequiredInstanceExtensions
    bool swapchain = false;                // enable VK_KHR_swapchain on the device
    bool quiet = false;                    // do not print validation messages to stderr
};

class VulkanContext;

// Device memory, freed and struck from the ledger when it goes out of scope.
class DeviceMemory {
public:
    DeviceMemory() = default;
    DeviceMemory(VulkanContext* ctx, VkDeviceMemory mem, uint64_t ledger_id, void* mapped)
        : ctx_(ctx), memory_(mem), ledger_id_(ledger_id), mapped_(mapped) {}
    ~DeviceMemory() { reset(); }
    DeviceMemory(DeviceMemory&& o) noexcept { *this = std::move(o); }
    DeviceMemory& operator=(DeviceMemory&& o) noexcept;
    DeviceMemory(const DeviceMemory&) = delete;
    DeviceMemory& operator=(const DeviceMemory&) = delete;

    VkDeviceMemory get() const { return memory_; }
    void* mapped() const { return mapped_; }
    void reset();

private:
    VulkanContext* ctx_ = nullptr;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    uint64_t ledger_id_ = 0;
    void* mapped_ = nullptr;
};

class VulkanContext {
public:
    explicit VulkanContext(const ContextOptions& options = {});
    ~VulkanContext();
    VulkanContext(const VulkanContext&) = delete;
    VulkanContext& operator=(const VulkanContext&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    VkCommandPool command_pool() const { return command_pool_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    std::string device_name() const { return properties_.deviceName; }
    MemoryLedger& ledger() { return ledger_; }

    // Size of the largest device-local heap (lavapipe: one 2 GiB heap).
    uint64_t device_heap_bytes() const;
    // Largest 3D image extent per axis for volume textures (RGBA8 and BC3 alike).
    uint32_t max_image_dim_3d() const;
    // Whether a 3D image of this format can be sampled with linear filtering and filled by
    // transfers (docs/architecture.md, section 6: textureCompressionBC alone does not promise 3D).
    bool supports_sampled_3d(VkFormat format, VkExtent3D extent) const;

    // Allocates memory for `req` with the given properties and records it in the ledger.
    DeviceMemory allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags props,
                          std::string purpose, MemoryKind kind, bool map = false);

    // Records commands into a one-time command buffer, submits it and waits.
    void submit_and_wait(const std::function<void(VkCommandBuffer)>& record);

    // Validation messages (warnings and errors) seen so far.
    std::size_t validation_message_count() const;
    std::vector<std::string> validation_messages() const;
    bool validation_enabled() const { return validation_; }

    // For the debug callback only.
    void report_validation(const std::string& message);

private:
    friend class DeviceMemory;
    uint32_t find_memory_type(uint32_t bits, VkMemoryPropertyFlags props) const;
    void destroy();  // releases whatever exists; safe to call twice

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkCommandPool command_pool_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_properties_{};
    MemoryLedger ledger_;
    bool validation_ = false;
    bool quiet_ = false;
    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
};

// Names and indices of the Vulkan devices present, for `--device` errors and `voltex info`.
std::vector<std::string> list_vulkan_devices();

}  // namespace voltex

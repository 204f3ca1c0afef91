// VulkanContext: instance, one physical device, one graphics queue, a command pool, and the
// memory ledger every allocation goes through. Headless rendering and the viewer share it;
// the viewer passes the instance extensions its window system needs.
//
// Its parts live in rooms of their own, the way Filament's Vulkan backend splits them: the
// instance and messenger (vulkan_instance), device choice (device_choice), allocation
// (device_memory), submission and uploads (submission.cpp), the validation log
// (validation_log) and the fault hook tests use (fault_injection). This file ties them.
//
// Validation: with ContextOptions::validation (or VOLTEX_VALIDATION=1 in the environment)
// the Khronos validation layer is enabled and every warning or error it reports is counted
// and kept, so tests can fail on any message.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/device_memory.h"
#include "gpu/fault_injection.h"
#include "gpu/memory_ledger.h"
#include "gpu/validation_log.h"
#include "gpu/vk_handles.h"

namespace voltex {

struct ContextOptions {
    bool validation = false;               // also on when VOLTEX_VALIDATION=1
    std::string device;                    // index or name substring; empty = first
    std::vector<std::string> instance_extensions;  // e.g. from glfwGetRequiredInstanceExtensions
    bool swapchain = false;                // enable VK_KHR_swapchain on the device
    bool quiet = false;                    // do not print validation messages to stderr
    // Where validation messages go; a fresh log when null. A test that keeps the pointer
    // reads what was reported at vkDestroyDevice (objects left alive) after the context dies.
    std::shared_ptr<ValidationLog> validation_log;
    // Calls made to fail (tests); merged with VOLTEX_FAULT, the environment winning per point.
    FaultPlan faults;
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

    // Records commands into a one-time command buffer, submits it and waits. `what` names the
    // work in errors ("the upload to volume 0 brick 2 ...").
    void submit_and_wait(const std::string& what, const std::function<void(VkCommandBuffer)>& record);
    // Submits the recorded `cb` to signal `fence`, without waiting (a staging ring's copies).
    // Throws voltex::Error naming `what` if the submission fails; then nothing was queued.
    void submit(const std::string& what, VkCommandBuffer cb, VkFence fence);
    // Called before each staging copy of `bytes` to `purpose`: where fault injection fails
    // an upload. Throws voltex::Error naming both.
    void begin_upload(VkDeviceSize bytes, const std::string& purpose);
    // How many allocations, uploads and submissions this context has made (tests).
    const FaultInjector& fault_counts() const { return faults_; }

    // Validation messages (warnings and errors) seen so far.
    std::size_t validation_message_count() const { return log_->count(); }
    std::vector<std::string> validation_messages() const { return log_->messages(); }
    bool validation_enabled() const { return validation_; }

private:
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
    std::shared_ptr<ValidationLog> log_;
    FaultInjector faults_;
};

}  // namespace voltex

// Device memory owned by one handle: freed, and struck from the context's ledger, when it
// goes out of scope. VulkanContext::allocate makes them.
#pragma once
#include <cstdint>
#include <utility>

#include <vulkan/vulkan.h>

namespace voltex {

class VulkanContext;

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

}  // namespace voltex

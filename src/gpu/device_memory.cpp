// Device memory: the allocation every buffer and image goes through, recorded in the ledger.
#include "gpu/device_memory.h"

#include "gpu/vulkan_context.h"
#include "util/huge_pages.h"

namespace voltex {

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
    const bool injected = faults_.should_fail(FaultPoint::Allocation);
    VkResult r = injected ? VK_ERROR_OUT_OF_DEVICE_MEMORY : vkAllocateMemory(device_, &ai, nullptr, &mem);
    if (r != VK_SUCCESS)
        throw Error("Vulkan: allocating " + std::to_string(req.size) + " bytes for " + purpose +
                    " failed: " + vk_result_name(r) + (injected ? " (injected fault)" : ""));
    void* mapped = nullptr;
    if (map) {
        r = vkMapMemory(device_, mem, 0, VK_WHOLE_SIZE, 0, &mapped);
        if (r != VK_SUCCESS) {
            vkFreeMemory(device_, mem, nullptr);
            throw Error("Vulkan: mapping " + std::to_string(req.size) + " bytes for " + purpose +
                        " failed: " + vk_result_name(r));
        }
    }
    // Memory the process writes (mapped staging on any device, and every host-visible
    // allocation on a CPU device such as lavapipe, where images live in the process's own
    // pages) costs a page fault per 4 KiB on its first write, about 14 us each on a virtual
    // machine: two thirds of uploading the MRI brain's 17 MiB. Huge pages over large ones cut
    // that to a few hundred faults. Advice only: a mapping the kernel cannot advise is left as
    // it is.
    const bool host_memory = memory_properties_.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
    if (host_memory && (mapped || properties_.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU)) {
        void* p = mapped;
        if (p || vkMapMemory(device_, mem, 0, VK_WHOLE_SIZE, 0, &p) == VK_SUCCESS) {
            advise_huge_pages(p, std::size_t(req.size));
            if (!mapped) vkUnmapMemory(device_, mem);
        }
    }
    uint64_t id = ledger_.add(std::move(purpose), kind, req.size,
                              memory_properties_.memoryTypes[type].heapIndex);
    return DeviceMemory(this, mem, id, mapped);
}

}  // namespace voltex

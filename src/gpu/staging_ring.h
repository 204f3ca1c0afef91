// A ring of staging buffers for uploads: the host fills one slot while the device copies
// from the ones filled before, and a slot is waited for only when it comes round again.
// With one staging buffer, every slab's copy was a submission and a wait, so the host's
// memcpy and the device's copy never overlapped (on lavapipe the copy is the CPU's too,
// on its queue thread, so the second core sat idle).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "gpu/gpu_resources.h"

namespace voltex {

class StagingRing {
public:
    // `slots` buffers of `slot_bytes` each, made now ("staging for `purpose`").
    StagingRing(VulkanContext& ctx, VkDeviceSize slot_bytes, uint32_t slots, const std::string& purpose);
    // Waits for every copy still in flight, so nothing is freed while the device reads it.
    ~StagingRing();
    StagingRing(const StagingRing&) = delete;
    StagingRing& operator=(const StagingRing&) = delete;

    VkDeviceSize slot_bytes() const { return slot_bytes_; }

    // The next slot, once its last copy is done: `bytes` (at most slot_bytes()) to be written
    // at `mapped` for `purpose` (the context's begin_upload, where faults are injected).
    struct Slot {
        void* mapped;
        VkBuffer buffer;
        uint32_t index;
    };
    Slot acquire(VkDeviceSize bytes, const std::string& purpose);
    // Records `record` (copies from the slot's buffer) into the slot's command buffer and
    // submits it without waiting. `what` names the work in errors.
    void submit(const Slot& slot, const std::string& what, const std::function<void(VkCommandBuffer)>& record);
    // Waits for every submitted copy; throws voltex::Error naming `what` if one failed.
    void finish(const std::string& what);

private:
    struct Entry {
        GpuBuffer buffer;
        VkCommandBuffer cb = VK_NULL_HANDLE;
        UniqueFence fence;
        bool in_flight = false;
    };
    void wait(Entry& e, const std::string& what);

    VulkanContext& ctx_;
    VkDeviceSize slot_bytes_;
    std::vector<Entry> slots_;
    uint32_t next_ = 0;
};

}  // namespace voltex

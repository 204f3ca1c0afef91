#include "gpu/staging_ring.h"

namespace voltex {

StagingRing::StagingRing(VulkanContext& ctx, VkDeviceSize slot_bytes, uint32_t slots, const std::string& purpose)
    : ctx_(ctx), slot_bytes_(slot_bytes) {
    slots_.resize(slots);
    for (uint32_t i = 0; i < slots; ++i) {
        Entry& e = slots_[i];
        e.buffer = create_buffer(ctx, slot_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true,
                                 "staging " + std::to_string(i + 1) + " of " + std::to_string(slots) + " for " + purpose,
                                 MemoryKind::Staging);
        e.cb = allocate_command_buffer(ctx.device(), ctx.command_pool());
        e.fence = make_fence(ctx.device());
    }
}

StagingRing::~StagingRing() {
    for (Entry& e : slots_) {
        if (e.in_flight) {
            VkFence f = e.fence;
            vkWaitForFences(ctx_.device(), 1, &f, VK_TRUE, UINT64_MAX);
        }
        if (e.cb) vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &e.cb);
    }
}

void StagingRing::wait(Entry& e, const std::string& what) {
    if (!e.in_flight) return;
    VkFence f = e.fence;
    const VkResult r = vkWaitForFences(ctx_.device(), 1, &f, VK_TRUE, UINT64_MAX);
    e.in_flight = false;
    if (r != VK_SUCCESS) throw Error("Vulkan: waiting for " + what + " failed: " + vk_result_name(r));
    vk_check(vkResetFences(ctx_.device(), 1, &f), "vkResetFences");
}

StagingRing::Slot StagingRing::acquire(VkDeviceSize bytes, const std::string& purpose) {
    if (bytes > slot_bytes_)
        throw Error("staging: " + std::to_string(bytes) + " bytes for " + purpose + " do not fit a slot of " +
                    std::to_string(slot_bytes_));
    Entry& e = slots_[next_];
    wait(e, "an earlier upload before " + purpose);
    ctx_.begin_upload(bytes, purpose);
    Slot s{e.buffer.mapped(), e.buffer.buffer, next_};
    next_ = (next_ + 1) % uint32_t(slots_.size());
    return s;
}

void StagingRing::submit(const Slot& slot, const std::string& what, const std::function<void(VkCommandBuffer)>& record) {
    Entry& e = slots_[slot.index];
    vk_check(vkResetCommandBuffer(e.cb, 0), "vkResetCommandBuffer");
    begin_one_time_commands(e.cb);
    record(e.cb);
    vk_check(vkEndCommandBuffer(e.cb), "vkEndCommandBuffer");
    ctx_.submit(what, e.cb, e.fence);
    e.in_flight = true;
}

void StagingRing::finish(const std::string& what) {
    for (Entry& e : slots_) wait(e, what);
}

}  // namespace voltex

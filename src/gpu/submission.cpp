// Work for the queue: one-time command buffers submitted and waited for, and the count of
// staging uploads (each a copy the queue will carry) that fault injection walks.
#include "gpu/vulkan_context.h"

namespace voltex {

void VulkanContext::begin_upload(VkDeviceSize bytes, const std::string& purpose) {
    if (faults_.should_fail(FaultPoint::Upload))
        throw Error("Vulkan: uploading " + std::to_string(bytes) + " bytes to " + purpose +
                    " failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (injected fault)");
}

void VulkanContext::submit_and_wait(const std::string& what, const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBuffer cb = allocate_command_buffer(device_, command_pool_);
    struct Free {
        VkDevice d; VkCommandPool p; VkCommandBuffer c;
        ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
    } guard{device_, command_pool_, cb};
    begin_one_time_commands(cb);
    record(cb);
    vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
    UniqueFence fence = make_fence(device_);
    VkFence fence_raw = fence;
    submit(what, cb, fence_raw);
    const VkResult r = vkWaitForFences(device_, 1, &fence_raw, VK_TRUE, UINT64_MAX);
    if (r != VK_SUCCESS) throw Error("Vulkan: submitting " + what + " failed: " + vk_result_name(r));
}

void VulkanContext::submit(const std::string& what, VkCommandBuffer cb, VkFence fence) {
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb;
    // An injected loss stands in for the driver's before anything reaches the queue, so the
    // recorded work is dropped the way a lost device drops it.
    const bool injected = faults_.should_fail(FaultPoint::Submission);
    const VkResult r = injected ? VK_ERROR_DEVICE_LOST : vkQueueSubmit(queue_, 1, &si, fence);
    if (r != VK_SUCCESS)
        throw Error("Vulkan: submitting " + what + " failed: " + vk_result_name(r) +
                    (injected ? " (injected fault)" : ""));
}

}  // namespace voltex

#include "viewer/presenter.h"

#include <chrono>
#include <cstring>

#include "gpu/gpu_resources.h"
#include "gpu/render_pass.h"

namespace voltex {
namespace {

UniqueSemaphore make_semaphore(VkDevice dev) {
    VkSemaphoreCreateInfo ci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s = VK_NULL_HANDLE;
    vk_check(vkCreateSemaphore(dev, &ci, nullptr, &s), "vkCreateSemaphore");
    return UniqueSemaphore(dev, s);
}

// Loads what the blit wrote, lets the UI draw over it, and leaves the image ready to present.
UniqueRenderPass make_overlay_pass(VkDevice dev, VkFormat format) {
    PassDesc d;
    d.format = format;
    d.load = VK_ATTACHMENT_LOAD_OP_LOAD;
    d.initial = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    d.final = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    // The blit's writes must land before the UI blends over them.
    d.dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
    d.dependency.dstSubpass = 0;
    d.dependency.srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    d.dependency.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    d.dependency.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    d.dependency.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    return make_render_pass(dev, d);
}

Rgba8Image to_rgba(const uint8_t* src, VkExtent2D extent, VkFormat format) {
    Rgba8Image p;
    p.width = extent.width;
    p.height = extent.height;
    p.rgba.assign(src, src + std::size_t(extent.width) * extent.height * 4);
    const bool bgra = format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_B8G8R8A8_SRGB;
    for (std::size_t i = 0; i < p.rgba.size(); i += 4) {
        if (bgra) std::swap(p.rgba[i], p.rgba[i + 2]);
        p.rgba[i + 3] = 255;  // the window is opaque whatever alpha the UI blending left
    }
    return p;
}

}  // namespace

Presenter::Presenter(VulkanContext& ctx, VkSurfaceKHR surface, VkExtent2D extent)
    : ctx_(ctx), surface_(surface) {
    const VkDevice dev = ctx.device();
    VkSurfaceFormatKHR format = choose_surface_format(ctx.physical_device(), surface);
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), format.format, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT))
        throw Error("view: the window's image format cannot be the target of a blit on '" +
                    ctx.device_name() + "'");
    swapchain_ = create_swapchain(ctx, surface, format, extent);
    overlay_pass_ = make_overlay_pass(dev, format.format);
    create_per_image_objects();
    for (InFlight& f : frames_) {
        f.acquired = make_semaphore(dev);
        f.done = make_fence(dev, true);  // the first wait passes
        f.cb = allocate_command_buffer(dev, ctx.command_pool());
    }
}

Presenter::~Presenter() {
    vkDeviceWaitIdle(ctx_.device());
    for (InFlight& f : frames_)
        if (f.cb) vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &f.cb);
}

void Presenter::check_blit_source(VkFormat format) const {
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(ctx_.physical_device(), format, &fp);
    if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT))
        throw Error("view: '" + ctx_.device_name() + "' cannot blit from this framebuffer format; "
                    "try another --framebuffer");
}

void Presenter::create_per_image_objects() {
    const VkDevice dev = ctx_.device();
    framebuffers_.clear();
    rendered_.clear();
    for (std::size_t i = 0; i < swapchain_.images.size(); ++i) {
        framebuffers_.push_back(make_framebuffer(dev, overlay_pass_, {swapchain_.views[i]}, swapchain_.extent.width,
                                                 swapchain_.extent.height));
        rendered_.push_back(make_semaphore(dev));
    }
}

void Presenter::recreate(VkExtent2D extent) {
    vkDeviceWaitIdle(ctx_.device());
    framebuffers_.clear();
    Swapchain next = create_swapchain(ctx_, surface_, swapchain_.format, extent, swapchain_.handle);
    swapchain_ = std::move(next);  // frees the old swapchain after the new one exists
    create_per_image_objects();
    stale_ = false;
}

std::optional<FrameResult> Presenter::draw(const FrameRecipe& recipe) {
    const VkDevice dev = ctx_.device();
    const auto t0 = std::chrono::steady_clock::now();
    InFlight& f = frames_[frame_];
    VkFence fence = f.done;
    // The frame that used these objects two frames ago: long done, unless a render queued
    // before it is still running.
    vk_check(vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    uint32_t index = 0;
    VkResult r = vkAcquireNextImageKHR(dev, swapchain_.handle, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
        stale_ = true;
        return std::nullopt;
    }
    if (r == VK_SUBOPTIMAL_KHR)
        stale_ = true;  // still presentable: draw this frame, recreate before the next
    else
        vk_check(r, "vkAcquireNextImageKHR");
    if (recipe.read_back && !swapchain_.can_read_back)
        throw Error("view: screenshot: this window's images cannot be read back on '" + ctx_.device_name() + "'");
    vk_check(vkResetFences(dev, 1, &fence), "vkResetFences");
    frame_ = (frame_ + 1) % kFramesInFlight;

    const VkExtent2D e = swapchain_.extent;
    const VkImage image = swapchain_.images[index];
    VkCommandBuffer cb = f.cb;
    vk_check(vkResetCommandBuffer(cb, 0), "vkResetCommandBuffer");
    begin_one_time_commands(cb);

    // The source is in TRANSFER_SRC_OPTIMAL, written by a transfer submitted earlier.
    transition_image(cb, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_ACCESS_TRANSFER_WRITE_BIT);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstSubresource = blit.srcSubresource;
    blit.srcOffsets[1] = {int32_t(e.width), int32_t(e.height), 1};
    blit.dstOffsets[1] = blit.srcOffsets[1];
    vkCmdBlitImage(cb, recipe.source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
    if (const auto& in = recipe.inset) {
        // Over the first blit's pixels: the two writes must not overlap out of order.
        VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0,
                             nullptr, 0, nullptr);
        VkImageBlit b2{};
        b2.srcSubresource = blit.srcSubresource;
        b2.dstSubresource = blit.srcSubresource;
        b2.srcOffsets[1] = {int32_t(in->extent.width), int32_t(in->extent.height), 1};
        b2.dstOffsets[0] = {in->at.x, in->at.y, 0};
        b2.dstOffsets[1] = {in->at.x + int32_t(in->extent.width), in->at.y + int32_t(in->extent.height), 1};
        vkCmdBlitImage(cb, in->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       1, &b2, VK_FILTER_NEAREST);
    }

    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = overlay_pass_;
    rb.framebuffer = framebuffers_[index];
    rb.renderArea = {{0, 0}, e};
    vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
    if (recipe.overlay) recipe.overlay(cb);
    vkCmdEndRenderPass(cb);

    GpuBuffer readback;
    if (recipe.read_back) {
        readback = create_buffer(ctx_, VkDeviceSize(e.width) * e.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                 true, "screenshot readback", MemoryKind::Readback);
        transition_image(cb, image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {e.width, e.height, 1};
        vkCmdCopyImageToBuffer(cb, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &region);
        transition_image(cb, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
        transfer_to_host_barrier(cb, readback.buffer);
    }
    vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");

    // Only the blit touches the swapchain image before the overlay pass: wait there.
    VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSemaphore acquired = f.acquired, rendered = rendered_[index];
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &rendered;
    vk_check(vkQueueSubmit(ctx_.queue(), 1, &si, fence), "vkQueueSubmit");

    FrameResult out;
    if (recipe.read_back) {
        vk_check(vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
        out.picture = to_rgba(static_cast<const uint8_t*>(readback.mapped()), e, swapchain_.format.format);
    }

    // With lavapipe the window system copies the picture on the CPU here, a few ms at
    // 1024x768; the next render is submitted after it, since a present queued behind a
    // render's parts would make this call wait for them.
    VkSwapchainKHR sc = swapchain_.handle;
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered;
    pi.swapchainCount = 1;
    pi.pSwapchains = &sc;
    pi.pImageIndices = &index;
    r = vkQueuePresentKHR(ctx_.queue(), &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
        stale_ = true;
    else
        vk_check(r, "vkQueuePresentKHR");
    out.frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace voltex

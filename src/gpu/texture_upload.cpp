#include "gpu/texture_upload.h"

#include <algorithm>
#include <cstring>

namespace voltex {

VkFormat vk_format(Encoding e) {
    switch (e) {
    case Encoding::Rgba8: return VK_FORMAT_R8G8B8A8_UNORM;
    case Encoding::Bc3:
    case Encoding::Bc3Gradient: return VK_FORMAT_BC3_UNORM_BLOCK;
    case Encoding::R8: return VK_FORMAT_R8_UNORM;
    case Encoding::R16: return VK_FORMAT_R16_UNORM;
    case Encoding::Bc4: return VK_FORMAT_BC4_UNORM_BLOCK;
    }
    return VK_FORMAT_UNDEFINED;
}

ImageDesc volume_image_desc(Encoding e, const std::array<uint32_t, 3>& dims) {
    ImageDesc d;
    d.type = VK_IMAGE_TYPE_3D;
    d.format = vk_format(e);
    d.extent = {dims[0], dims[1], dims[2]};
    d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    return d;
}

namespace {

void check_uploadable(VulkanContext& ctx, const EncodedTexture& tex, const ImageDesc& desc, const std::string& purpose) {
    if (!ctx.supports_sampled_3d(desc.format, desc.extent))
        throw Error(std::string("Vulkan: device '") + ctx.device_name() + "' cannot sample a " +
                    std::to_string(tex.dims[0]) + "x" + std::to_string(tex.dims[1]) + "x" +
                    std::to_string(tex.dims[2]) + " 3D image in " + encoding_name(tex.encoding) +
                    " with linear filtering");
    if (tex.bytes.size() != encoded_size(tex.encoding, tex.dims))
        throw Error("texture upload: " + purpose + " holds " + std::to_string(tex.bytes.size()) +
                    " bytes, expected " + std::to_string(encoded_size(tex.encoding, tex.dims)));
}

// The copy of z slices [z0, z0 + nz) from the start of `staging` into `img`, with the
// transitions around it (from UNDEFINED for the first slab).
void record_slab_copy(VkCommandBuffer cb, VkBuffer staging, VkImage img, const std::array<uint32_t, 3>& dims,
                      uint32_t z0, uint32_t nz) {
    VkImageLayout from = z0 == 0 ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    transition_image(cb, img, from, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.bufferOffset = 0;
    region.bufferRowLength = 0;  // tightly packed: rows of whole blocks for BC3
    region.bufferImageHeight = 0;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {0, 0, int32_t(z0)};
    region.imageExtent = {dims[0], dims[1], nz};
    vkCmdCopyBufferToImage(cb, staging, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    transition_image(cb, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT);
}

}  // namespace

GpuImage upload_volume_texture(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose,
                               VkDeviceSize staging_limit) {
    const ImageDesc desc = volume_image_desc(tex.encoding, tex.dims);
    check_uploadable(ctx, tex, desc, purpose);
    GpuImage img = create_image(ctx, desc, purpose, MemoryKind::VolumeTexture);
    const VkDeviceSize slice_bytes = encoded_size(tex.encoding, {tex.dims[0], tex.dims[1], 1});
    const uint32_t slab = uint32_t(std::clamp<VkDeviceSize>(staging_limit / slice_bytes, 1, tex.dims[2]));
    GpuBuffer staging = create_buffer(ctx, slice_bytes * slab, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                      true, "staging for " + purpose, MemoryKind::Staging);

    for (uint32_t z0 = 0; z0 < tex.dims[2]; z0 += slab) {
        const uint32_t nz = std::min(slab, tex.dims[2] - z0);
        ctx.begin_upload(slice_bytes * nz, purpose);
        std::memcpy(staging.mapped(), tex.bytes.data() + slice_bytes * z0, slice_bytes * nz);
        ctx.submit_and_wait("the upload to " + purpose,
                            [&](VkCommandBuffer cb) { record_slab_copy(cb, staging.buffer, img.image, tex.dims, z0, nz); });
    }
    return img;
}

PendingTextureUpload::PendingTextureUpload(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose)
    : ctx_(ctx) {
    const ImageDesc desc = volume_image_desc(tex.encoding, tex.dims);
    check_uploadable(ctx, tex, desc, purpose);
    image_ = create_image(ctx, desc, purpose, MemoryKind::VolumeTexture);
    staging_ = create_buffer(ctx, tex.bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, "staging for " + purpose,
                             MemoryKind::Staging);
    ctx.begin_upload(tex.bytes.size(), purpose);
    std::memcpy(staging_.mapped(), tex.bytes.data(), tex.bytes.size());
    cb_ = allocate_command_buffer(ctx.device(), ctx.command_pool());
    begin_one_time_commands(cb_);
    record_slab_copy(cb_, staging_.buffer, image_.image, tex.dims, 0, tex.dims[2]);
    vk_check(vkEndCommandBuffer(cb_), "vkEndCommandBuffer");
    fence_ = make_fence(ctx.device());
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb_;
    vk_check(vkQueueSubmit(ctx.queue(), 1, &si, fence_), "vkQueueSubmit");
}

PendingTextureUpload::~PendingTextureUpload() {
    if (fence_) {
        VkFence f = fence_;
        vkWaitForFences(ctx_.device(), 1, &f, VK_TRUE, UINT64_MAX);
    }
    if (cb_) vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &cb_);
}

bool PendingTextureUpload::done() const { return vkGetFenceStatus(ctx_.device(), fence_) == VK_SUCCESS; }

GpuImage PendingTextureUpload::take_image() { return std::move(image_); }

}  // namespace voltex

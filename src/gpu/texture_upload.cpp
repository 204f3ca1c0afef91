#include "gpu/texture_upload.h"

#include <algorithm>
#include <cstring>

#include "gpu/staging_ring.h"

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

void check_sampled_3d(VulkanContext& ctx, Encoding e, const std::array<uint32_t, 3>& dims) {
    const ImageDesc desc = volume_image_desc(e, dims);
    if (!ctx.supports_sampled_3d(desc.format, desc.extent))
        throw Error(std::string("Vulkan: device '") + ctx.device_name() + "' cannot sample a " +
                    std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
                    " 3D image in " + encoding_name(e) + " with linear filtering");
}

namespace {

void check_uploadable(VulkanContext& ctx, const EncodedTexture& tex, const std::string& purpose) {
    check_sampled_3d(ctx, tex.encoding, tex.dims);
    if (tex.bytes.size() != encoded_size(tex.encoding, tex.dims))
        throw Error("texture upload: " + purpose + " holds " + std::to_string(tex.bytes.size()) +
                    " bytes, expected " + std::to_string(encoded_size(tex.encoding, tex.dims)));
}

}  // namespace

void record_slab_copy(VkCommandBuffer cb, VkBuffer staging, VkImage img, const std::array<uint32_t, 3>& dims,
                      uint32_t z0, uint32_t nz) {
    if (z0 == 0)
        transition_image(cb, img, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.bufferOffset = 0;
    region.bufferRowLength = 0;  // tightly packed: rows of whole blocks for BC3
    region.bufferImageHeight = 0;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {0, 0, int32_t(z0)};
    region.imageExtent = {dims[0], dims[1], nz};
    vkCmdCopyBufferToImage(cb, staging, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    if (z0 + nz == dims[2])
        transition_image(cb, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
}

std::vector<GpuImage> upload_volume_textures(VulkanContext& ctx, const std::vector<TextureUpload>& uploads,
                                             VkDeviceSize staging_limit, uint32_t staging_slots) {
    std::vector<GpuImage> images;  // before the ring: on an error the ring waits, then these go
    if (uploads.empty()) return images;
    // Every texture is checked before anything is allocated or copied.
    for (const TextureUpload& u : uploads)
        check_uploadable(ctx, *u.texture, u.purpose);
    // Slots of the staging limit shared out, but no larger than the largest texture needs,
    // and never smaller than one z slice of any; no more slots than there are slabs.
    auto slice_bytes_of = [](const EncodedTexture& t) { return encoded_size(t.encoding, {t.dims[0], t.dims[1], 1}); };
    auto slab_of = [&](const EncodedTexture& t, VkDeviceSize slot) {
        return uint32_t(std::clamp<VkDeviceSize>(slot / slice_bytes_of(t), 1, t.dims[2]));
    };
    VkDeviceSize slot = 0, slice_max = 0;
    for (const TextureUpload& u : uploads) {
        slot = std::max<VkDeviceSize>(slot, u.texture->bytes.size());
        slice_max = std::max(slice_max, slice_bytes_of(*u.texture));
    }
    slot = std::max(std::min(slot, staging_limit / staging_slots), slice_max);
    uint64_t slabs = 0;
    for (const TextureUpload& u : uploads) {
        const uint32_t slab = slab_of(*u.texture, slot);
        slabs += (u.texture->dims[2] + slab - 1) / slab;
    }
    const std::string ring_purpose =
        uploads[0].purpose + (uploads.size() > 1 ? " and " + std::to_string(uploads.size() - 1) + " more" : "");
    StagingRing ring(ctx, slot, uint32_t(std::min<uint64_t>(staging_slots, slabs)), ring_purpose);
    images.reserve(uploads.size());
    for (const TextureUpload& u : uploads) {
        const EncodedTexture& tex = *u.texture;
        images.push_back(create_image(ctx, volume_image_desc(tex.encoding, tex.dims), u.purpose, MemoryKind::VolumeTexture));
        const VkImage img = images.back().image;
        const VkDeviceSize slice_bytes = slice_bytes_of(tex);
        const uint32_t slab = slab_of(tex, slot);
        for (uint32_t z0 = 0; z0 < tex.dims[2]; z0 += slab) {
            const uint32_t nz = std::min(slab, tex.dims[2] - z0);
            const StagingRing::Slot s = ring.acquire(slice_bytes * nz, u.purpose);
            std::memcpy(s.mapped, tex.bytes.data() + slice_bytes * z0, slice_bytes * nz);
            ring.submit(s, "the upload to " + u.purpose,
                        [&](VkCommandBuffer cb) { record_slab_copy(cb, s.buffer, img, tex.dims, z0, nz); });
        }
    }
    ring.finish("the upload to " + ring_purpose);
    return images;
}

GpuImage upload_volume_texture(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose,
                               VkDeviceSize staging_limit) {
    std::vector<GpuImage> images = upload_volume_textures(ctx, {{&tex, std::move(purpose)}}, staging_limit);
    return std::move(images[0]);
}

PendingTextureUpload::PendingTextureUpload(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose)
    : ctx_(ctx) {
    const ImageDesc desc = volume_image_desc(tex.encoding, tex.dims);
    check_uploadable(ctx, tex, purpose);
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

// Uploading encoded volume textures into sampled 3D images through staging buffers.
#pragma once
#include <string>
#include <vector>

#include "codec/texture_encoding.h"
#include "gpu/gpu_resources.h"

namespace voltex {

VkFormat vk_format(Encoding e);  // R8G8B8A8_UNORM, BC3_UNORM_BLOCK, R8_UNORM, R16_UNORM, BC4_UNORM_BLOCK

ImageDesc volume_image_desc(Encoding e, const std::array<uint32_t, 3>& dims);

// Throws voltex::Error if the device cannot sample a 3D image of `e` and `dims` with linear
// filtering.
void check_sampled_3d(VulkanContext& ctx, Encoding e, const std::array<uint32_t, 3>& dims);

// Records the copy of z slices [z0, z0 + nz) from the start of `staging` into `img`: the first
// slab takes the image from UNDEFINED to TRANSFER_DST_OPTIMAL, the last to
// SHADER_READ_ONLY_OPTIMAL. The slabs between stay in TRANSFER_DST_OPTIMAL: their copies write
// disjoint slices, so copies queued one after another need no barrier between them.
void record_slab_copy(VkCommandBuffer cb, VkBuffer staging, VkImage img, const std::array<uint32_t, 3>& dims,
                      uint32_t z0, uint32_t nz);

// A texture to upload and what it is for (in errors and the memory ledger).
struct TextureUpload {
    const EncodedTexture* texture;
    std::string purpose;
};

// Creates the images and fills them, in z slabs through a ring of `staging_slots` staging
// buffers (no more than there are slabs) that share `staging_limit` bytes
// (gpu/staging_ring.h): the next slab is copied on the host while the device copies the
// last, the textures one after another through the one ring. Every texture is checked
// before anything is allocated. BC3 copy regions are block-aligned; the last block row/column may overhang the image
// edge as Vulkan allows. Leaves the images in SHADER_READ_ONLY_OPTIMAL, every copy finished.
// Throws voltex::Error if the device cannot sample a format in 3D.
std::vector<GpuImage> upload_volume_textures(VulkanContext& ctx, const std::vector<TextureUpload>& uploads,
                                             VkDeviceSize staging_limit = VkDeviceSize(64) << 20,
                                             uint32_t staging_slots = 2);
// One texture the same way.
GpuImage upload_volume_texture(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose,
                               VkDeviceSize staging_limit = VkDeviceSize(64) << 20);

// An upload submitted without waiting (the viewer's, so that its loop goes on): the image,
// the staging buffer that holds every byte, and the fence of the one submission. The
// destructor waits for the fence, so nothing is freed while the device still copies.
class PendingTextureUpload {
public:
    PendingTextureUpload(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose);
    ~PendingTextureUpload();
    PendingTextureUpload(const PendingTextureUpload&) = delete;
    PendingTextureUpload& operator=(const PendingTextureUpload&) = delete;

    bool done() const;  // never blocks
    // The image, SHADER_READ_ONLY_OPTIMAL once done(); call only then.
    GpuImage take_image();

private:
    VulkanContext& ctx_;
    GpuImage image_;
    GpuBuffer staging_;
    VkCommandBuffer cb_ = VK_NULL_HANDLE;
    UniqueFence fence_;
};

}  // namespace voltex

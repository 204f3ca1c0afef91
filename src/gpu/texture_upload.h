// Uploading encoded volume textures into sampled 3D images through a staging buffer.
#pragma once
#include <string>

#include "codec/texture_encoding.h"
#include "gpu/gpu_resources.h"

namespace voltex {

VkFormat vk_format(Encoding e);  // R8G8B8A8_UNORM, BC3_UNORM_BLOCK, R8_UNORM, R16_UNORM, BC4_UNORM_BLOCK

ImageDesc volume_image_desc(Encoding e, const std::array<uint32_t, 3>& dims);

// Creates the image and fills it, in z slabs of at most `staging_limit` bytes so the staging
// buffer stays small next to the texture. BC3 copy regions are block-aligned; the last block
// row/column may overhang the image edge as Vulkan allows. Leaves the image in
// SHADER_READ_ONLY_OPTIMAL. Throws voltex::Error if the device cannot sample the format in 3D.
GpuImage upload_volume_texture(VulkanContext& ctx, const EncodedTexture& tex, std::string purpose,
                               VkDeviceSize staging_limit = VkDeviceSize(64) << 20);

}  // namespace voltex

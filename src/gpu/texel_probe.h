// Reads back what the GPU's texture unit returns for every texel of a 3D image (texelFetch,
// no filtering): how tests check that the GPU decodes BC3 blocks as our decoder does.
#pragma once
#include <vector>

#include "gpu/gpu_resources.h"

namespace voltex {

// RGBA per texel in [0, 1], x fastest. The image must be in SHADER_READ_ONLY_OPTIMAL.
std::vector<float> fetch_texels(VulkanContext& ctx, const GpuImage& image);

}  // namespace voltex

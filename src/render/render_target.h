// The offscreen colour targets the slice renderer draws into, with their render pass and
// framebuffer, and the readback of the final picture to the host.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/gpu_resources.h"
#include "util/png_io.h"

namespace voltex {

enum class FramebufferFormat { Rgba8, Rgba16f, Rgba32f };
const char* framebuffer_name(FramebufferFormat f);  // "rgba8", "rgba16f", "rgba32f"
std::optional<FramebufferFormat> parse_framebuffer(const std::string& s);
VkFormat vk_format(FramebufferFormat f);
uint32_t texel_bytes(FramebufferFormat f);

struct TargetDesc {
    uint32_t width = 512, height = 512;
    FramebufferFormat format = FramebufferFormat::Rgba16f;
    glm::vec3 background{0.0f};
};

// An image with a one-subpass render pass that clears it. `final_layout`: what the pass
// leaves it in (TRANSFER_SRC for readback and blits, SHADER_READ_ONLY for a target that a
// later pass samples).
struct RenderTarget {
    GpuImage image;
    UniqueRenderPass pass;
    UniqueFramebuffer framebuffer;
    uint32_t width = 0, height = 0;
};

// The usage of every render target (what memory estimates must create their images with).
inline constexpr VkImageUsageFlags kRenderTargetUsage =
    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;

RenderTarget create_render_target(VulkanContext& ctx, uint32_t width, uint32_t height, VkFormat format,
                                  VkImageLayout final_layout, const std::string& purpose);

// Copies the target (TRANSFER_SRC_OPTIMAL) to the host as linear float RGBA.
std::vector<float> read_back_float(VulkanContext& ctx, const RenderTarget& t, FramebufferFormat format);

// The one conversion to 8 bits of the whole pipeline: round to nearest, clamped.
Rgba8Image to_rgba8(const std::vector<float>& rgba, uint32_t width, uint32_t height);

}  // namespace voltex

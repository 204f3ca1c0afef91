#include "render/render_target.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "gpu/render_pass.h"

namespace voltex {

const char* framebuffer_name(FramebufferFormat f) {
    switch (f) {
        case FramebufferFormat::Rgba8: return "rgba8";
        case FramebufferFormat::Rgba16f: return "rgba16f";
        case FramebufferFormat::Rgba32f: return "rgba32f";
    }
    return "?";
}

std::optional<FramebufferFormat> parse_framebuffer(const std::string& s) {
    if (s == "rgba8") return FramebufferFormat::Rgba8;
    if (s == "rgba16f") return FramebufferFormat::Rgba16f;
    if (s == "rgba32f") return FramebufferFormat::Rgba32f;
    return std::nullopt;
}

VkFormat vk_format(FramebufferFormat f) {
    switch (f) {
        case FramebufferFormat::Rgba8: return VK_FORMAT_R8G8B8A8_UNORM;
        case FramebufferFormat::Rgba16f: return VK_FORMAT_R16G16B16A16_SFLOAT;
        case FramebufferFormat::Rgba32f: return VK_FORMAT_R32G32B32A32_SFLOAT;
    }
    return VK_FORMAT_UNDEFINED;
}

uint32_t texel_bytes(FramebufferFormat f) {
    switch (f) {
        case FramebufferFormat::Rgba8: return 4;
        case FramebufferFormat::Rgba16f: return 8;
        case FramebufferFormat::Rgba32f: return 16;
    }
    return 4;
}

RenderTarget create_render_target(VulkanContext& ctx, uint32_t width, uint32_t height, VkFormat format,
                                  VkImageLayout final_layout, const std::string& purpose) {
    RenderTarget t;
    t.width = width, t.height = height;
    ImageDesc d;
    d.type = VK_IMAGE_TYPE_2D;
    d.format = format;
    d.extent = {width, height, 1};
    d.usage = kRenderTargetUsage;  // sampled: by a later pass, or by the early-termination mask
    t.image = create_image(ctx, d, purpose, MemoryKind::RenderTarget);

    PassDesc p;
    p.format = format;
    p.load = VK_ATTACHMENT_LOAD_OP_CLEAR;
    p.initial = VK_IMAGE_LAYOUT_UNDEFINED;
    p.final = final_layout;
    // Make the colour writes visible to what follows: a transfer (readback or blit), or a
    // later pass's fragment shader.
    p.dependency.srcSubpass = 0;
    p.dependency.dstSubpass = VK_SUBPASS_EXTERNAL;
    p.dependency.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    p.dependency.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    const bool sampled = final_layout == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    p.dependency.dstStageMask = sampled ? VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT : VK_PIPELINE_STAGE_TRANSFER_BIT;
    p.dependency.dstAccessMask = sampled ? VK_ACCESS_SHADER_READ_BIT : VK_ACCESS_TRANSFER_READ_BIT;
    t.pass = make_render_pass(ctx.device(), p);

    t.framebuffer = make_framebuffer(ctx.device(), t.pass, {t.image.view}, width, height);
    return t;
}

std::vector<float> read_back_float(VulkanContext& ctx, const RenderTarget& t, FramebufferFormat format) {
    const uint32_t w = t.width, h = t.height, tb = texel_bytes(format);
    GpuBuffer buf = create_buffer(ctx, VkDeviceSize(w) * h * tb, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, "readback",
                                  MemoryKind::Readback);
    ctx.submit_and_wait("the readback", [&](VkCommandBuffer cb) {
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {w, h, 1};
        vkCmdCopyImageToBuffer(cb, t.image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf.buffer, 1, &region);
        transfer_to_host_barrier(cb, buf.buffer);
    });
    std::vector<float> out(std::size_t(w) * h * 4);
    const uint8_t* src = static_cast<const uint8_t*>(buf.mapped());
    for (std::size_t i = 0; i < out.size(); ++i) {
        switch (format) {
            case FramebufferFormat::Rgba8: out[i] = float(src[i]) / 255.0f; break;
            case FramebufferFormat::Rgba16f: {
                uint16_t hbits;
                std::memcpy(&hbits, src + 2 * i, 2);
                out[i] = glm::unpackHalf1x16(hbits);
                break;
            }
            case FramebufferFormat::Rgba32f: std::memcpy(&out[i], src + 4 * i, 4); break;
        }
    }
    return out;
}

Rgba8Image to_rgba8(const std::vector<float>& f, uint32_t width, uint32_t height) {
    Rgba8Image p;
    p.width = width;
    p.height = height;
    p.rgba.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
        float v = std::isfinite(f[i]) ? std::clamp(f[i], 0.0f, 1.0f) : 0.0f;
        p.rgba[i] = uint8_t(std::lround(v * 255.0f));
    }
    return p;
}

}  // namespace voltex

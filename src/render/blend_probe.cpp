#include "render/blend_probe.h"

#include <cmath>
#include <map>
#include <mutex>

#include <glm/gtc/packing.hpp>

#include "gpu/render_pass.h"
#include "render/slice_pipelines.h"
#include "shaders/probe_frag.h"
#include "shaders/resolve_vert.h"

namespace voltex {
namespace {

constexpr int kBlends = 64;
constexpr float kColour = 0.0313f, kAlpha = 0.05f;  // premultiplied; small, so rounding shows

// x rounded to a half float (normal range), to nearest even or toward zero.
double to_half(double x, bool nearest) {
    if (x == 0) return 0;
    int e;
    std::frexp(std::abs(x), &e);                  // |x| = m * 2^e, m in [0.5, 1)
    const double ulp = std::ldexp(1.0, e - 11);   // 11 significant bits
    double q = std::abs(x) / ulp;
    q = nearest ? std::nearbyint(q) : std::floor(q);
    return std::copysign(q * ulp, x);
}

// The probe's sums, blended as the device would if it rounded so.
double model(bool nearest) {
    double d = 0;
    for (int i = 0; i < kBlends; ++i) d = to_half(double(kColour) + d * (1.0 - double(kAlpha)), nearest);
    return d;
}

bool blendable(VulkanContext& ctx, VkFormat f) {
    VkFormatProperties p{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), f, &p);
    return (p.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT) != 0;
}

HalfBlendRounding run_probe(VulkanContext& ctx) {
    VkDevice dev = ctx.device();
    RenderTarget t = create_render_target(ctx, 4, 4, VK_FORMAT_R16G16B16A16_SFLOAT,
                                          VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, "blend probe");
    UniquePipelineLayout layout = make_pipeline_layout(dev, VK_NULL_HANDLE, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16});
    UniqueShaderModule vs = make_shader_module(dev, spv_resolve_vert, sizeof(spv_resolve_vert));
    UniqueShaderModule fs = make_shader_module(dev, spv_probe_frag, sizeof(spv_probe_frag));
    PipelineDesc d;
    d.layout = layout;
    d.pass = t.pass;
    d.vertex = vs;
    d.fragment = fs;
    d.blend.blendEnable = VK_TRUE;
    d.blend.srcColorBlendFactor = d.blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    d.blend.dstColorBlendFactor = d.blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    d.blend.colorBlendOp = d.blend.alphaBlendOp = VK_BLEND_OP_ADD;
    d.blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                             VK_COLOR_COMPONENT_A_BIT;
    UniquePipeline pipeline = make_pipeline(dev, d);
    ctx.submit_and_wait("the blend probe", [&](VkCommandBuffer cb) {
        VkClearValue clear{};
        VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        rb.renderPass = t.pass;
        rb.framebuffer = t.framebuffer;
        rb.renderArea = {{0, 0}, {4, 4}};
        rb.clearValueCount = 1;
        rb.pClearValues = &clear;
        vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
        set_full_viewport(cb, 4, 4);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        const float colour[4] = {kColour, kColour, kColour, kAlpha};
        vkCmdPushConstants(cb, layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16, colour);
        for (int i = 0; i < kBlends; ++i) vkCmdDraw(cb, 3, 1, 0, 0);
        vkCmdEndRenderPass(cb);
    });
    const double got = read_back_float(ctx, t, FramebufferFormat::Rgba16f)[0];
    if (got == model(true)) return HalfBlendRounding::Nearest;
    if (got == model(false)) return HalfBlendRounding::TowardZero;
    return HalfBlendRounding::Other;
}

}  // namespace

const char* rounding_name(HalfBlendRounding r) {
    switch (r) {
    case HalfBlendRounding::Nearest: return "to nearest";
    case HalfBlendRounding::TowardZero: return "toward zero";
    case HalfBlendRounding::Other: return "neither to nearest nor toward zero";
    }
    return "?";
}

HalfBlendRounding probe_half_blend_rounding(VulkanContext& ctx) {
    // One answer per physical device for the life of the process: the driver decides it.
    static std::mutex mutex;
    static std::map<VkPhysicalDevice, HalfBlendRounding> known;
    std::lock_guard lock(mutex);
    auto it = known.find(ctx.physical_device());
    if (it != known.end()) return it->second;
    HalfBlendRounding r = run_probe(ctx);
    known[ctx.physical_device()] = r;
    return r;
}

FramebufferChoice choose_framebuffer(VulkanContext& ctx, double slices) {
    const HalfBlendRounding r = probe_half_blend_rounding(ctx);
    char why[200];
    if (r == HalfBlendRounding::Nearest && slices <= kMaxHalfFloatSlices) {
        std::snprintf(why, sizeof why, "auto: rgba16f (half-float blending rounds to nearest; %.0f slices)", slices);
        return {FramebufferFormat::Rgba16f, why};
    }
    if (!blendable(ctx, VK_FORMAT_R32G32B32A32_SFLOAT)) {
        std::snprintf(why, sizeof why, "auto: rgba16f (the device cannot blend rgba32f; half-float blending rounds %s)",
                      rounding_name(r));
        return {FramebufferFormat::Rgba16f, why};
    }
    if (r != HalfBlendRounding::Nearest)
        std::snprintf(why, sizeof why, "auto: rgba32f (half-float blending rounds %s)", rounding_name(r));
    else
        std::snprintf(why, sizeof why, "auto: rgba32f (%.0f slices, over %.0f for half floats)", slices,
                      kMaxHalfFloatSlices);
    return {FramebufferFormat::Rgba32f, why};
}

}  // namespace voltex

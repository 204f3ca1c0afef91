// The pipelines that draw proxy slices: one layout (a descriptor set per brick: its volume
// texture, its volume's TF tables and uniform block; push constants per draw), and one
// pipeline per slice mode, made from shaders/slice.frag's specialization constants when a
// scene first needs it.
#pragma once
#include <compare>
#include <initializer_list>
#include <map>
#include <tuple>

#include "codec/texture_encoding.h"
#include "gpu/vulkan_context.h"
#include "render/render_modes.h"

namespace voltex {

// The push constants of shaders/slice.vert and slice.frag.
struct SlicePushConstants {
    float view_proj[16];
    float eye_exponent[4];   // eye; slice step / Δ0
    float forward_ortho[4];  // view direction; 1 for orthographic
    float texel[4];          // one texel of the brick's image in texture coordinates; half a slice (world)
    float window[4];         // caps: window low, 1 / width (texture units), 1 = grayscale
};
static_assert(sizeof(SlicePushConstants) <= 128, "the push constants every device offers");

// The frame's uniform block of shaders/slice.frag (std140): the clip planes, which cut each
// slab where they cut the polygons (world space, kept where n.p + d >= 0); how many are in
// use is the pipelines' CLIPS (SliceMode::clips).
struct SliceFrameUniforms {
    float clip_planes[kMaxClipPlanes][4];
};

// The specialization constants of shaders/slice.frag: what a slice samples and how it blends.
struct SliceMode {
    int source = 0;             // 0 premultiplied RGBA, 1 straight RGBA, 2 scalar R, 3 gradient + scalar A
    bool preintegrated = false;
    int shading = 0;            // 0 none, 1 stored gradient, 2 central differences
    int blend = 0;              // 0 composite, 1 max, 2 max of 1 - s, 3 sum, 4 a clip plane's cap
    int steps = 1;              // composite: slabs of one step each that a slice stands for
    bool slabs = false;         // composite: slices stand for slabs cut to their boxes (SLABS)
    int clips = 0;              // slabs: the clip planes that cut them (CLIPS)
    auto operator<=>(const SliceMode&) const = default;
};

// What a volume of this encoding draws with under these settings. Pre-classified textures
// carry no gradient and no scalar: they ignore shading, and projection modes refuse them.
SliceMode slice_mode(Encoding e, BlendMode blend, const Shading& shading, bool preintegrated);

class SlicePipelines {
public:
    explicit SlicePipelines(VulkanContext& ctx);
    VkDescriptorSetLayout set_layout() const { return set_layout_; }
    VkPipelineLayout layout() const { return layout_; }
    VkSampler sampler() const { return sampler_; }
    // The pipeline of `mode` for `pass` (made on first use). `front_to_back`: composite
    // "under" and test the early-termination mask (a pass with its stencil attachment,
    // render/early_termination.h).
    VkPipeline get(const SliceMode& mode, VkRenderPass pass, bool front_to_back = false);

private:
    VulkanContext& ctx_;
    UniqueDescriptorSetLayout set_layout_;
    UniquePipelineLayout layout_;
    UniqueSampler sampler_;
    UniqueShaderModule vertex_, fragment_;
    std::map<std::tuple<SliceMode, VkRenderPass, bool>, UniquePipeline> pipelines_;
};

UniqueShaderModule make_shader_module(VkDevice dev, const uint32_t* code, std::size_t bytes);

// A sampler without mipmaps that clamps to the edge.
UniqueSampler make_sampler(VkDevice dev, VkFilter filter);

// One descriptor set of `bindings` combined image samplers (bindings 0..n-1, fragment stage),
// with its layout and the pool it lives in: what the full-screen passes sample through.
struct SamplerSet {
    UniqueDescriptorSetLayout layout;
    UniqueDescriptorPool pool;
    VkDescriptorSet set = VK_NULL_HANDLE;
};
SamplerSet make_sampler_set(VkDevice dev, uint32_t bindings);
// Writes `images` to bindings 0, 1, ... of `set` (SHADER_READ_ONLY_OPTIMAL images).
void write_sampler_set(VkDevice dev, VkDescriptorSet set, std::initializer_list<VkDescriptorImageInfo> images);

// A pipeline layout of at most one descriptor set layout (VK_NULL_HANDLE: none) and one push
// constant range: what every pipeline here takes.
UniquePipelineLayout make_pipeline_layout(VkDevice dev, VkDescriptorSetLayout set_layout, VkPushConstantRange push);

// The fixed-function state every pipeline here shares: one colour attachment (or none), and
// the pass's depth/stencil state where it has that attachment.
struct PipelineDesc {
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkRenderPass pass = VK_NULL_HANDLE;
    VkShaderModule vertex = VK_NULL_HANDLE, fragment = VK_NULL_HANDLE;
    const VkSpecializationInfo* specialization = nullptr;
    const VkPipelineVertexInputStateCreateInfo* vertex_input = nullptr;  // null: no vertex buffers
    VkPipelineColorBlendAttachmentState blend{};
    uint32_t color_attachments = 1;  // 0: a stencil-only pass
    const VkPipelineDepthStencilStateCreateInfo* depth_stencil = nullptr;  // null: none
};
UniquePipeline make_pipeline(VkDevice dev, const PipelineDesc& d);

}  // namespace voltex

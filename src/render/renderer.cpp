#include "render/renderer.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gpu/render_pass.h"
#include "shaders/slice_frag.h"
#include "shaders/slice_vert.h"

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

namespace {

struct PushConstants {
    float view_proj[16];
    float eye_exponent[4];
    float forward_ortho[4];
};

uint32_t texel_bytes(FramebufferFormat f) {
    switch (f) {
        case FramebufferFormat::Rgba8: return 4;
        case FramebufferFormat::Rgba16f: return 8;
        case FramebufferFormat::Rgba32f: return 16;
    }
    return 4;
}

UniqueShaderModule make_shader(VkDevice dev, const uint32_t* code, std::size_t bytes) {
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = bytes;
    ci.pCode = code;
    VkShaderModule m = VK_NULL_HANDLE;
    vk_check(vkCreateShaderModule(dev, &ci, nullptr, &m), "vkCreateShaderModule");
    return UniqueShaderModule(dev, m);
}

}  // namespace

struct Renderer::Impl {
    VulkanContext& ctx;
    VkDevice dev;
    GpuImage target;
    UniqueRenderPass render_pass;
    UniqueFramebuffer framebuffer;
    UniqueDescriptorSetLayout set_layout;
    UniquePipelineLayout pipeline_layout;
    UniquePipeline pipeline;
    UniqueSampler sampler;
    UniqueDescriptorPool descriptor_pool;
    std::vector<VkDescriptorSet> sets;
    std::vector<DrawBox> boxes;
    GpuBuffer vertices;

    explicit Impl(VulkanContext& c) : ctx(c), dev(c.device()) {}

    void create_target(const TargetDesc& t) {
        ImageDesc d;
        d.type = VK_IMAGE_TYPE_2D;
        d.format = vk_format(t.format);
        d.extent = {t.width, t.height, 1};
        d.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        target = create_image(ctx, d, std::string("render target ") + framebuffer_name(t.format),
                              MemoryKind::RenderTarget);
    }

    void create_render_pass(VkFormat format) {
        ColorPassDesc d;
        d.format = format;
        d.load = VK_ATTACHMENT_LOAD_OP_CLEAR;
        d.initial = VK_IMAGE_LAYOUT_UNDEFINED;
        d.final = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        // Make the colour writes visible to the transfer (readback or blit) that follows.
        d.dependency.srcSubpass = 0;
        d.dependency.dstSubpass = VK_SUBPASS_EXTERNAL;
        d.dependency.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        d.dependency.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        d.dependency.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
        d.dependency.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        render_pass = make_color_pass(dev, d);
    }

    void create_framebuffer(const TargetDesc& t) {
        VkImageView view = target.view;
        VkFramebufferCreateInfo ci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        ci.renderPass = render_pass;
        ci.attachmentCount = 1;
        ci.pAttachments = &view;
        ci.width = t.width;
        ci.height = t.height;
        ci.layers = 1;
        VkFramebuffer fb = VK_NULL_HANDLE;
        vk_check(vkCreateFramebuffer(dev, &ci, nullptr, &fb), "vkCreateFramebuffer");
        framebuffer = UniqueFramebuffer(dev, fb);
    }

    void create_pipeline() {
        VkDescriptorSetLayoutBinding binding{};
        binding.binding = 0;
        binding.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        binding.descriptorCount = 1;
        binding.stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT;
        VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        li.bindingCount = 1;
        li.pBindings = &binding;
        VkDescriptorSetLayout sl = VK_NULL_HANDLE;
        vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &sl), "vkCreateDescriptorSetLayout");
        set_layout = UniqueDescriptorSetLayout(dev, sl);

        VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                 sizeof(PushConstants)};
        VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        VkDescriptorSetLayout layouts[] = {set_layout};
        pli.setLayoutCount = 1;
        pli.pSetLayouts = layouts;
        pli.pushConstantRangeCount = 1;
        pli.pPushConstantRanges = &push;
        VkPipelineLayout pl = VK_NULL_HANDLE;
        vk_check(vkCreatePipelineLayout(dev, &pli, nullptr, &pl), "vkCreatePipelineLayout");
        pipeline_layout = UniquePipelineLayout(dev, pl);

        auto vs = make_shader(dev, spv_slice_vert, sizeof(spv_slice_vert));
        auto fs = make_shader(dev, spv_slice_frag, sizeof(spv_slice_frag));
        VkPipelineShaderStageCreateInfo stages[2]{};
        stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
        stages[0].module = vs;
        stages[0].pName = "main";
        stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
        stages[1].module = fs;
        stages[1].pName = "main";

        VkVertexInputBindingDescription vb{0, sizeof(SliceVertex), VK_VERTEX_INPUT_RATE_VERTEX};
        VkVertexInputAttributeDescription attrs[2] = {
            {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, pos)},
            {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, tex)}};
        VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        vi.vertexBindingDescriptionCount = 1;
        vi.pVertexBindingDescriptions = &vb;
        vi.vertexAttributeDescriptionCount = 2;
        vi.pVertexAttributeDescriptions = attrs;
        VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
        ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
        vp.viewportCount = 1;
        vp.scissorCount = 1;
        VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
        rs.polygonMode = VK_POLYGON_MODE_FILL;
        rs.cullMode = VK_CULL_MODE_NONE;
        rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
        rs.lineWidth = 1.0f;
        VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
        ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
        // Premultiplied "over", back to front (DESIGN.md section 5).
        VkPipelineColorBlendAttachmentState blend{};
        blend.blendEnable = VK_TRUE;
        blend.srcColorBlendFactor = VK_BLEND_FACTOR_ONE;
        blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        blend.colorBlendOp = VK_BLEND_OP_ADD;
        blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        blend.alphaBlendOp = VK_BLEND_OP_ADD;
        blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                               VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
        VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
        cb.attachmentCount = 1;
        cb.pAttachments = &blend;
        VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
        VkPipelineDynamicStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
        ds.dynamicStateCount = 2;
        ds.pDynamicStates = dyn;

        VkGraphicsPipelineCreateInfo pi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
        pi.stageCount = 2;
        pi.pStages = stages;
        pi.pVertexInputState = &vi;
        pi.pInputAssemblyState = &ia;
        pi.pViewportState = &vp;
        pi.pRasterizationState = &rs;
        pi.pMultisampleState = &ms;
        pi.pColorBlendState = &cb;
        pi.pDynamicState = &ds;
        pi.layout = pipeline_layout;
        pi.renderPass = render_pass;
        VkPipeline p = VK_NULL_HANDLE;
        vk_check(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &pi, nullptr, &p),
                 "vkCreateGraphicsPipelines");
        pipeline = UniquePipeline(dev, p);

        VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
        si.magFilter = VK_FILTER_LINEAR;
        si.minFilter = VK_FILTER_LINEAR;
        si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
        si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        si.maxLod = 0.0f;
        VkSampler s = VK_NULL_HANDLE;
        vk_check(vkCreateSampler(dev, &si, nullptr, &s), "vkCreateSampler");
        sampler = UniqueSampler(dev, s);
    }

    void ensure_vertex_capacity(VkDeviceSize bytes) {
        if (vertices.size >= bytes && vertices.buffer) return;
        VkDeviceSize size = 1 << 16;
        while (size < bytes) size *= 2;
        vertices = GpuBuffer{};
        vertices = create_buffer(ctx, size, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true,
                                 "slice vertices", MemoryKind::Geometry);
    }
};

Renderer::Renderer(VulkanContext& ctx, const TargetDesc& target)
    : impl_(std::make_unique<Impl>(ctx)), target_(target) {
    if (target.width == 0 || target.height == 0 || target.width > 16384 || target.height > 16384)
        throw Error("--width/--height: image size must be 1 to 16384 pixels, got " +
                    std::to_string(target.width) + "x" + std::to_string(target.height));
    impl_->create_target(target);
    impl_->create_render_pass(vk_format(target.format));
    impl_->create_framebuffer(target);
    impl_->create_pipeline();
}

Renderer::~Renderer() {
    if (impl_) vkDeviceWaitIdle(impl_->dev);
}

VkImage Renderer::target_image() const { return impl_->target.image; }

void Renderer::set_boxes(const std::vector<DrawBox>& boxes) {
    Impl& m = *impl_;
    vkDeviceWaitIdle(m.dev);
    m.boxes = boxes;
    m.sets.clear();
    m.descriptor_pool.reset();
    if (boxes.empty()) return;
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(boxes.size())};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = uint32_t(boxes.size());
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorPool(m.dev, &pi, nullptr, &pool), "vkCreateDescriptorPool");
    m.descriptor_pool = UniqueDescriptorPool(m.dev, pool);
    std::vector<VkDescriptorSetLayout> layouts(boxes.size(), m.set_layout.get());
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool;
    ai.descriptorSetCount = uint32_t(boxes.size());
    ai.pSetLayouts = layouts.data();
    m.sets.resize(boxes.size());
    vk_check(vkAllocateDescriptorSets(m.dev, &ai, m.sets.data()), "vkAllocateDescriptorSets");
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        VkDescriptorImageInfo ii{m.sampler, boxes[i].texture->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = m.sets[i];
        w.dstBinding = 0;
        w.descriptorCount = 1;
        w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w.pImageInfo = &ii;
        vkUpdateDescriptorSets(m.dev, 1, &w, 0, nullptr);
    }
}

FrameInfo Renderer::record(VkCommandBuffer cb, const Camera& cam, glm::dvec3 scene_centre,
                           double step, double delta0) {
    Impl& m = *impl_;
    FrameInfo info;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<SliceBox> slice_boxes;
    for (auto& b : m.boxes) slice_boxes.push_back(b.box);
    SliceGeometry geo = build_slice_geometry(slice_boxes, cam, scene_centre, step);
    info.planes = geo.planes;
    info.polygons = geo.polygons;
    if (!geo.vertices.empty()) {
        VkDeviceSize bytes = geo.vertices.size() * sizeof(SliceVertex);
        m.ensure_vertex_capacity(bytes);
        std::memcpy(m.vertices.mapped(), geo.vertices.data(), bytes);
    }
    info.geometry_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    VkClearValue clear{};
    clear.color = {{target_.background.r, target_.background.g, target_.background.b, 1.0f}};
    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = m.render_pass;
    rb.framebuffer = m.framebuffer;
    rb.renderArea = {{0, 0}, {target_.width, target_.height}};
    rb.clearValueCount = 1;
    rb.pClearValues = &clear;
    vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
    if (!geo.draws.empty()) {
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.pipeline);
        VkViewport viewport{0, 0, float(target_.width), float(target_.height), 0, 1};
        VkRect2D scissor{{0, 0}, {target_.width, target_.height}};
        vkCmdSetViewport(cb, 0, 1, &viewport);
        vkCmdSetScissor(cb, 0, 1, &scissor);
        VkDeviceSize offset = 0;
        VkBuffer vb = m.vertices.buffer;
        vkCmdBindVertexBuffers(cb, 0, 1, &vb, &offset);
        PushConstants pc{};
        glm::mat4 vp(cam.view_proj);
        std::memcpy(pc.view_proj, glm::value_ptr(vp), sizeof(pc.view_proj));
        pc.eye_exponent[0] = float(cam.eye.x);
        pc.eye_exponent[1] = float(cam.eye.y);
        pc.eye_exponent[2] = float(cam.eye.z);
        pc.eye_exponent[3] = float(step / delta0);
        pc.forward_ortho[0] = float(cam.forward.x);
        pc.forward_ortho[1] = float(cam.forward.y);
        pc.forward_ortho[2] = float(cam.forward.z);
        pc.forward_ortho[3] = cam.orthographic ? 1.0f : 0.0f;
        vkCmdPushConstants(cb, m.pipeline_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                           0, sizeof(pc), &pc);
        uint32_t bound = UINT32_MAX;
        for (const DrawRange& d : geo.draws) {
            if (d.box != bound) {
                vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.pipeline_layout, 0, 1,
                                        &m.sets[d.box], 0, nullptr);
                bound = d.box;
            }
            vkCmdDraw(cb, d.vertex_count, 1, d.first_vertex, 0);
            ++info.draw_calls;
        }
    }
    vkCmdEndRenderPass(cb);
    return info;
}

FrameInfo Renderer::render(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0) {
    FrameInfo info;
    auto t0 = std::chrono::steady_clock::now();
    impl_->ctx.submit_and_wait([&](VkCommandBuffer cb) { info = record(cb, cam, scene_centre, step, delta0); });
    info.gpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() -
                  info.geometry_ms;
    return info;
}

std::vector<float> Renderer::read_back_float() {
    Impl& m = *impl_;
    const uint32_t w = target_.width, h = target_.height, tb = texel_bytes(target_.format);
    GpuBuffer buf = create_buffer(m.ctx, VkDeviceSize(w) * h * tb, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  true, "readback", MemoryKind::Readback);
    m.ctx.submit_and_wait([&](VkCommandBuffer cb) {
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {w, h, 1};
        vkCmdCopyImageToBuffer(cb, m.target.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf.buffer, 1, &region);
        transfer_to_host_barrier(cb, buf.buffer);
    });
    std::vector<float> out(std::size_t(w) * h * 4);
    const uint8_t* src = static_cast<const uint8_t*>(buf.mapped());
    for (std::size_t i = 0; i < out.size(); ++i) {
        switch (target_.format) {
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

Rgba8Image Renderer::read_back() {
    std::vector<float> f = read_back_float();
    Rgba8Image p;
    p.width = target_.width;
    p.height = target_.height;
    p.rgba.resize(f.size());
    // The one conversion to 8 bits of the whole pipeline (DESIGN.md section 5, precision).
    for (std::size_t i = 0; i < f.size(); ++i) {
        float v = std::isfinite(f[i]) ? std::clamp(f[i], 0.0f, 1.0f) : 0.0f;
        p.rgba[i] = uint8_t(std::lround(v * 255.0f));
    }
    return p;
}

}  // namespace voltex

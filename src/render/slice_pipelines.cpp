#include "render/slice_pipelines.h"

#include <array>
#include <cstddef>
#include <vector>

#include "render/early_termination.h"
#include "render/slice_geometry.h"
#include "shaders/slice_frag.h"
#include "shaders/slice_vert.h"

namespace voltex {

SliceMode slice_mode(Encoding e, BlendMode blend, const Shading& shading, bool preintegrated) {
    SliceMode m;
    switch (e) {
    case Encoding::Rgba8: m.source = 0; break;
    case Encoding::Bc3: m.source = 1; break;  // straight colour (classify/classify.h)
    case Encoding::R8:
    case Encoding::R16:
    case Encoding::Bc4: m.source = 2; break;
    case Encoding::Bc3Gradient: m.source = 3; break;
    }
    const bool scalar = is_scalar(e);
    m.preintegrated = scalar && preintegrated && blend == BlendMode::Composite;
    if (shading.enabled && scalar && blend == BlendMode::Composite) m.shading = has_gradient(e) ? 1 : 2;
    switch (blend) {
    case BlendMode::Composite: m.blend = 0; break;
    case BlendMode::Mip: m.blend = 1; break;
    case BlendMode::MinIp: m.blend = 2; break;
    case BlendMode::Average: m.blend = 3; break;
    }
    if (m.blend != 0 && !scalar)
        throw Error(std::string("--blend ") + blend_name(blend) + ": needs a scalar encoding (r8, r16, bc4, "
                                                                  "bc3-gradient or auto), not " + encoding_name(e));
    return m;
}

UniqueShaderModule make_shader_module(VkDevice dev, const uint32_t* code, std::size_t bytes) {
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = bytes;
    ci.pCode = code;
    VkShaderModule m = VK_NULL_HANDLE;
    vk_check(vkCreateShaderModule(dev, &ci, nullptr, &m), "vkCreateShaderModule");
    return UniqueShaderModule(dev, m);
}

UniqueSampler make_sampler(VkDevice dev, VkFilter filter) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = filter;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.maxLod = 0.0f;
    VkSampler s = VK_NULL_HANDLE;
    vk_check(vkCreateSampler(dev, &si, nullptr, &s), "vkCreateSampler");
    return UniqueSampler(dev, s);
}

SamplerSet make_sampler_set(VkDevice dev, uint32_t bindings) {
    SamplerSet out;
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (uint32_t i = 0; i < bindings; ++i)
        b[i] = {i, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = bindings;
    li.pBindings = b.data();
    VkDescriptorSetLayout sl = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &sl), "vkCreateDescriptorSetLayout");
    out.layout = UniqueDescriptorSetLayout(dev, sl);
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, bindings};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorPool(dev, &pi, nullptr, &pool), "vkCreateDescriptorPool");
    out.pool = UniqueDescriptorPool(dev, pool);
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &sl;
    vk_check(vkAllocateDescriptorSets(dev, &ai, &out.set), "vkAllocateDescriptorSets");
    return out;
}

void write_sampler_set(VkDevice dev, VkDescriptorSet set, std::initializer_list<VkDescriptorImageInfo> images) {
    std::vector<VkWriteDescriptorSet> w;
    for (const VkDescriptorImageInfo& image : images) {
        VkWriteDescriptorSet x{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        x.dstSet = set;
        x.dstBinding = uint32_t(w.size());
        x.descriptorCount = 1;
        x.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        x.pImageInfo = &image;
        w.push_back(x);
    }
    vkUpdateDescriptorSets(dev, uint32_t(w.size()), w.data(), 0, nullptr);
}

UniquePipelineLayout make_pipeline_layout(VkDevice dev, VkDescriptorSetLayout set_layout, VkPushConstantRange push) {
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = set_layout != VK_NULL_HANDLE ? 1 : 0;
    pli.pSetLayouts = &set_layout;
    pli.pushConstantRangeCount = 1;
    pli.pPushConstantRanges = &push;
    VkPipelineLayout pl = VK_NULL_HANDLE;
    vk_check(vkCreatePipelineLayout(dev, &pli, nullptr, &pl), "vkCreatePipelineLayout");
    return UniquePipelineLayout(dev, pl);
}

UniquePipeline make_pipeline(VkDevice dev, const PipelineDesc& d) {
    VkPipelineShaderStageCreateInfo stages[2]{};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = d.vertex;
    stages[0].pName = "main";
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = d.fragment;
    stages[1].pName = "main";
    stages[1].pSpecializationInfo = d.specialization;
    VkPipelineVertexInputStateCreateInfo no_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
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
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = d.color_attachments;
    cb.pAttachments = d.color_attachments ? &d.blend : nullptr;
    VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    ds.dynamicStateCount = 2;
    ds.pDynamicStates = dyn;

    VkGraphicsPipelineCreateInfo pi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pi.stageCount = 2;
    pi.pStages = stages;
    pi.pVertexInputState = d.vertex_input ? d.vertex_input : &no_input;
    pi.pInputAssemblyState = &ia;
    pi.pViewportState = &vp;
    pi.pRasterizationState = &rs;
    pi.pMultisampleState = &ms;
    pi.pColorBlendState = &cb;
    pi.pDepthStencilState = d.depth_stencil;
    pi.pDynamicState = &ds;
    pi.layout = d.layout;
    pi.renderPass = d.pass;
    VkPipeline p = VK_NULL_HANDLE;
    vk_check(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &pi, nullptr, &p), "vkCreateGraphicsPipelines");
    return UniquePipeline(dev, p);
}

SlicePipelines::SlicePipelines(VulkanContext& ctx) : ctx_(ctx) {
    VkDevice dev = ctx.device();
    // 0-2: the volume texture and the TF tables; 3: the volume's uniforms; 4: the frame's
    // (SliceFrameUniforms).
    std::array<VkDescriptorSetLayoutBinding, 5> bindings{};
    for (uint32_t i = 0; i < 5; ++i) {
        bindings[i].binding = i;
        bindings[i].descriptorType = i >= 3 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT;
    }
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = uint32_t(bindings.size());
    li.pBindings = bindings.data();
    VkDescriptorSetLayout sl = VK_NULL_HANDLE;
    vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &sl), "vkCreateDescriptorSetLayout");
    set_layout_ = UniqueDescriptorSetLayout(dev, sl);

    layout_ = make_pipeline_layout(
        dev, set_layout_, {VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(SlicePushConstants)});

    vertex_ = make_shader_module(dev, spv_slice_vert, sizeof(spv_slice_vert));
    fragment_ = make_shader_module(dev, spv_slice_frag, sizeof(spv_slice_frag));

    sampler_ = make_sampler(dev, VK_FILTER_LINEAR);
}

VkPipeline SlicePipelines::get(const SliceMode& mode, VkRenderPass pass, bool front_to_back) {
    auto key = std::make_tuple(mode, pass, front_to_back);
    if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;

    struct Constants {
        int32_t source;
        VkBool32 preintegrated;
        int32_t shading, blend, steps;
        VkBool32 slabs;
        int32_t clips;
    } values{mode.source, mode.preintegrated ? VK_TRUE : VK_FALSE, mode.shading, mode.blend, mode.steps,
             mode.slabs ? VK_TRUE : VK_FALSE, mode.clips};
    const VkSpecializationMapEntry entries[7] = {{0, offsetof(Constants, source), 4},
                                                 {1, offsetof(Constants, preintegrated), 4},
                                                 {2, offsetof(Constants, shading), 4},
                                                 {3, offsetof(Constants, blend), 4},
                                                 {4, offsetof(Constants, steps), 4},
                                                 {5, offsetof(Constants, slabs), 4},
                                                 {6, offsetof(Constants, clips), 4}};
    VkSpecializationInfo spec{7, entries, sizeof(values), &values};

    VkVertexInputBindingDescription vb{0, sizeof(SliceVertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attrs[7] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, pos)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, tex)},
        {2, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, half_slab)},
        {3, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, box_lo)},
        {4, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, box_hi)},
        {5, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, own_lo)},
        {6, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SliceVertex, own_hi)}};
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &vb;
    vi.vertexAttributeDescriptionCount = 7;
    vi.pVertexAttributeDescriptions = attrs;

    PipelineDesc d;
    d.layout = layout_;
    d.pass = pass;
    d.vertex = vertex_;
    d.fragment = fragment_;
    d.specialization = &spec;
    d.vertex_input = &vi;
    d.blend.blendEnable = VK_TRUE;
    d.blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                             VK_COLOR_COMPONENT_A_BIT;
    const VkPipelineDepthStencilStateCreateInfo mask = unmasked_stencil_test();
    const bool composite = mode.blend == 0 || mode.blend == 4;  // a cap blends as a slice does
    if (composite && front_to_back) {
        // Premultiplied "under", front to back, where the ray has not terminated.
        d.blend.srcColorBlendFactor = d.blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
        d.blend.dstColorBlendFactor = d.blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        d.blend.colorBlendOp = d.blend.alphaBlendOp = VK_BLEND_OP_ADD;
        d.depth_stencil = &mask;
    } else if (composite) {
        // Premultiplied "over", back to front (docs/architecture.md, "Compositing").
        d.blend.srcColorBlendFactor = d.blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        d.blend.dstColorBlendFactor = d.blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        d.blend.colorBlendOp = d.blend.alphaBlendOp = VK_BLEND_OP_ADD;
    } else {
        // MAX ignores the factors; the sum of the average adds every sample.
        d.blend.srcColorBlendFactor = d.blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        d.blend.dstColorBlendFactor = d.blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        d.blend.colorBlendOp = d.blend.alphaBlendOp = mode.blend == 3 ? VK_BLEND_OP_ADD : VK_BLEND_OP_MAX;
    }
    UniquePipeline p = make_pipeline(ctx_.device(), d);
    VkPipeline raw = p;
    pipelines_.emplace(key, std::move(p));
    return raw;
}

}  // namespace voltex

#include "gpu/texel_probe.h"

#include <cstring>

#include "shaders/texel_probe_comp.h"

namespace voltex {

std::vector<float> fetch_texels(VulkanContext& ctx, const GpuImage& image) {
    VkDevice dev = ctx.device();
    const VkExtent3D e = image.desc.extent;
    const VkDeviceSize count = VkDeviceSize(e.width) * e.height * e.depth;
    GpuBuffer out = create_buffer(ctx, count * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, "texel probe",
                                  MemoryKind::Readback);

    VkDescriptorSetLayoutBinding b[2]{};
    b[0] = {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    b[1] = {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = 2;
    li.pBindings = b;
    VkDescriptorSetLayout sl_raw;
    vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &sl_raw), "vkCreateDescriptorSetLayout");
    UniqueDescriptorSetLayout set_layout(dev, sl_raw);
    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, 16};
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &sl_raw;
    pli.pushConstantRangeCount = 1;
    pli.pPushConstantRanges = &push;
    VkPipelineLayout pl_raw;
    vk_check(vkCreatePipelineLayout(dev, &pli, nullptr, &pl_raw), "vkCreatePipelineLayout");
    UniquePipelineLayout layout(dev, pl_raw);

    VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    mi.codeSize = sizeof(spv_texel_probe_comp);
    mi.pCode = spv_texel_probe_comp;
    VkShaderModule m_raw;
    vk_check(vkCreateShaderModule(dev, &mi, nullptr, &m_raw), "vkCreateShaderModule");
    UniqueShaderModule module(dev, m_raw);
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.layout = layout;
    VkPipeline p_raw;
    vk_check(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &p_raw), "vkCreateComputePipelines");
    UniquePipeline pipeline(dev, p_raw);

    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = VK_FILTER_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    VkSampler s_raw;
    vk_check(vkCreateSampler(dev, &si, nullptr, &s_raw), "vkCreateSampler");
    UniqueSampler sampler(dev, s_raw);

    VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1}};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.maxSets = 1;
    dpi.poolSizeCount = 2;
    dpi.pPoolSizes = sizes;
    VkDescriptorPool dp_raw;
    vk_check(vkCreateDescriptorPool(dev, &dpi, nullptr, &dp_raw), "vkCreateDescriptorPool");
    UniqueDescriptorPool pool(dev, dp_raw);
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = dp_raw;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &sl_raw;
    VkDescriptorSet set;
    vk_check(vkAllocateDescriptorSets(dev, &ai, &set), "vkAllocateDescriptorSets");
    VkDescriptorImageInfo ii{s_raw, image.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorBufferInfo bi{out.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w[2]{};
    w[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w[0].dstSet = set;
    w[0].dstBinding = 0;
    w[0].descriptorCount = 1;
    w[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w[0].pImageInfo = &ii;
    w[1] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w[1].dstSet = set;
    w[1].dstBinding = 1;
    w[1].descriptorCount = 1;
    w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[1].pBufferInfo = &bi;
    vkUpdateDescriptorSets(dev, 2, w, 0, nullptr);

    ctx.submit_and_wait("the texel probe", [&](VkCommandBuffer cb) {
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, nullptr);
        int32_t dims[4] = {int32_t(e.width), int32_t(e.height), int32_t(e.depth), 0};
        vkCmdPushConstants(cb, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 16, dims);
        vkCmdDispatch(cb, uint32_t((count + 63) / 64), 1, 1);
        VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0,
                             nullptr, 0, nullptr);
    });
    std::vector<float> texels(count * 4);
    std::memcpy(texels.data(), out.mapped(), texels.size() * sizeof(float));
    return texels;
}

}  // namespace voltex

#include "render/tf_textures.h"

#include <cstring>

#include <glm/gtc/packing.hpp>

#include "classify/scalar_fields.h"

namespace voltex {
namespace {

constexpr VkDeviceSize kTableBytes = VkDeviceSize(kTfTableSize) * 8;
constexpr VkDeviceSize kPreintBytes = VkDeviceSize(kPreintegrationSize) * kPreintegrationSize * 8;

void to_half(const std::vector<std::array<float, 4>>& src, void* dst) {
    auto* out = static_cast<uint16_t*>(dst);
    for (std::size_t i = 0; i < src.size(); ++i)
        for (int c = 0; c < 4; ++c) out[4 * i + c] = glm::packHalf1x16(src[i][c]);
}

void copy_to_image(VkCommandBuffer cb, VkBuffer src, VkDeviceSize offset, const GpuImage& img, bool first) {
    transition_image(cb, img.image, first ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.bufferOffset = offset;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = img.desc.extent;
    vkCmdCopyBufferToImage(cb, src, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    transition_image(cb, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT);
}

}  // namespace

TfTextures create_tf_textures(VulkanContext& ctx, const std::string& purpose) {
    TfTextures t;
    ImageDesc d;
    d.format = VK_FORMAT_R16G16B16A16_SFLOAT;
    d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    d.type = VK_IMAGE_TYPE_1D;
    d.extent = {kTfTableSize, 1, 1};
    t.table = create_image(ctx, d, "TF table of " + purpose, MemoryKind::TfTable);
    d.type = VK_IMAGE_TYPE_2D;
    d.extent = {kPreintegrationSize, kPreintegrationSize, 1};
    t.preint = create_image(ctx, d, "pre-integration table of " + purpose, MemoryKind::TfTable);
    t.uniforms = create_buffer(ctx, sizeof(VolumeUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true,
                               "uniforms of " + purpose, MemoryKind::TfTable);
    t.staging = create_buffer(ctx, kTableBytes + kPreintBytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true,
                              "TF staging of " + purpose, MemoryKind::Staging);
    std::memset(t.uniforms.mapped(), 0, sizeof(VolumeUniforms));
    // Both images defined from the start (zeros), so every descriptor is valid to sample.
    ctx.begin_upload(kTableBytes + kPreintBytes, "TF tables of " + purpose);
    std::memset(t.staging.mapped(), 0, kTableBytes + kPreintBytes);
    ctx.submit_and_wait("the TF tables' upload", [&](VkCommandBuffer cb) {
        copy_to_image(cb, t.staging.buffer, 0, t.table, true);
        copy_to_image(cb, t.staging.buffer, kTableBytes, t.preint, true);
    });
    return t;
}

void write_tf_tables(VulkanContext& ctx, TfTextures& t, const TfTable& table, const PreintegrationTable* preint) {
    ctx.begin_upload(preint ? kTableBytes + kPreintBytes : kTableBytes, "TF tables");
    uint8_t* staged = static_cast<uint8_t*>(t.staging.mapped());
    to_half(table.entries, staged);
    if (preint) to_half(preintegration_texels(*preint, table), staged + kTableBytes);
    ctx.submit_and_wait("the TF tables' upload", [&](VkCommandBuffer cb) {
        copy_to_image(cb, t.staging.buffer, 0, t.table, false);
        if (preint) copy_to_image(cb, t.staging.buffer, kTableBytes, t.preint, false);
    });
    auto* u = static_cast<VolumeUniforms*>(t.uniforms.mapped());
    u->tables[0] = float(kTfTableSize);
    u->tables[1] = float(kPreintegrationSize);
    if (preint) {
        t.preint_exponent = preint->exponent;
        u->tables[2] = float(preint->exponent);
    }
}

void write_volume_uniforms(TfTextures& t, const glm::dmat4& unit_to_world, const std::array<uint32_t, 3>& dims,
                           const Shading& shading, const ScalarWindow& window, ValueRange range,
                           double gradient_scale) {
    // A gradient in index space: world = M^-T * diag(dims) * g, M the linear part of the
    // volume's placement (unit cube -> world).
    glm::dmat3 m(unit_to_world);
    glm::dmat3 n = glm::transpose(glm::inverse(m)) * glm::dmat3(glm::dvec3(dims[0], 0, 0), glm::dvec3(0, dims[1], 0),
                                                                glm::dvec3(0, 0, dims[2]));
    auto* u = static_cast<VolumeUniforms*>(t.uniforms.mapped());
    std::memset(u->normal_matrix, 0, sizeof(u->normal_matrix));
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) u->normal_matrix[4 * c + r] = float(n[c][r]);
    u->normal_matrix[15] = 1;
    u->shading[0] = shading.ambient, u->shading[1] = shading.diffuse;
    u->shading[2] = shading.specular, u->shading[3] = shading.shininess;
    // What multiplies a gradient's length into the fade: a stored gradient is in units of
    // the scale (range widths), a computed one in window widths (texture units).
    u->tables[3] = float(gradient_scale > 0 ? gradient_scale / kFullShadeGradient
                                            : window.width() / range_width(range) / kFullShadeGradient);
}

}  // namespace voltex

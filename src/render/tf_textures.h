// A volume's transfer-function tables on the GPU, for scalar encodings: the 1-D TF table and
// the pre-integrated 2-D table (classify/tf_tables.h) as RGBA16F images, and the volume's
// uniform block. Created once per volume; a TF edit or a new slice spacing rewrites them
// through their own staging buffer, so it allocates nothing.
#pragma once
#include <glm/glm.hpp>

#include "classify/tf_tables.h"
#include "gpu/gpu_resources.h"
#include "render/render_modes.h"

namespace voltex {

// The uniform block of shaders/slice.frag (std140), one per volume.
struct VolumeUniforms {
    float normal_matrix[16];  // columns 0-2: index-space gradient -> world gradient
    float shading[4];         // ambient, diffuse, specular, shininess
    float tables[4];          // 1-D table size, 2-D table size, step / Δ0 of the 2-D table,
                              // fade per unit of gradient length
};

struct TfTextures {
    GpuImage table;      // kTfTableSize x 1, RGBA16F
    GpuImage preint;     // kPreintegrationSize^2, RGBA16F: straight colour, log2 transmittance
    GpuBuffer uniforms;  // VolumeUniforms, host visible
    GpuBuffer staging;   // both tables' texels, host visible
    double preint_exponent = -1;  // what the 2-D table was built for; -1: not yet
};

TfTextures create_tf_textures(VulkanContext& ctx, const std::string& purpose);

// Uploads the tables (`preint` may be null: the 2-D table stays as it is) and waits.
void write_tf_tables(VulkanContext& ctx, TfTextures& t, const TfTable& table, const PreintegrationTable* preint);

// Writes the uniform block: the normal matrix of a volume of `dims` placed by
// `unit_to_world`, the shading parameters, and the factor of the fade (classify/scalar_fields.h)
// for a texture over `window` of a volume of value range `range` whose gradient is stored
// with `gradient_scale` (bc3-gradient), or computed in the shader (0).
void write_volume_uniforms(TfTextures& t, const glm::dmat4& unit_to_world, const std::array<uint32_t, 3>& dims,
                           const Shading& shading, const ScalarWindow& window, ValueRange range,
                           double gradient_scale);

}  // namespace voltex

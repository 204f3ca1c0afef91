// CPU reference renderer, for tests and error measurements only.
//
// The same camera, boxes and premultiplied RGBA voxels as the GPU renderer, integrated per
// pixel in double precision by ray marching with a fine step: trilinear interpolation with
// texel centres at (i + 1/2) / n and clamp-to-edge (as the GPU sampler), the same clamp
// rgb <= a, opacity corrected for the step, composited front to back, background last.
#pragma once
#include <vector>

#include "util/worker_pool.h"
#include "render/camera.h"
#include "render/slice_geometry.h"
#include "volume/rgba_volume.h"

namespace voltex {

struct ReferenceBox {
    const RgbaVolume* texels = nullptr;  // the texture the box samples (whole image)
    SliceBox box;
};

struct ReferenceImage {
    uint32_t width = 0, height = 0;
    std::vector<double> rgb;  // 3 per pixel, row 0 at the top, display values in [0, 1]
};

// `step` is the ray-marching step and `delta0` the opacity reference length, both in world
// units. Boxes that overlap are sampled in the order given at every step.
ReferenceImage render_reference(const std::vector<ReferenceBox>& boxes, const Camera& cam,
                                double step, double delta0, glm::dvec3 background,
                                WorkerPool& pool);

// Trilinear sample of premultiplied RGBA (components in [0, 1]) at texture coordinate t.
glm::dvec4 sample_trilinear(const RgbaVolume& v, glm::dvec3 t);

}  // namespace voltex

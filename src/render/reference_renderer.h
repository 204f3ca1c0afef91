// CPU reference renderer, for tests and error measurements only: the truth each GPU mode
// is measured against.
//
// The same camera and volume placement as the GPU renderer, integrated per pixel in double
// precision by ray marching with a fine step, trilinear interpolation with texel centres at
// (i + 1/2) / n and clamp-to-edge (as the GPU sampler), composited front to back, background
// last. A volume is either
//  - pre-classified: the voxels classified in double precision (the truth of rgba8 and bc3:
//    classification at the voxels, before any 8-bit rounding: at opacity 3/255 the
//    premultiplied bytes of skin (0.9, 0.55, 0.45) are (3, 2, 1), a hue off by a quarter),
//    or texels as stored, premultiplied, or straight colour premultiplied after filtering
//    (what a decoded bc3 texture shows), with the clamp rgb <= a, opacity corrected for the
//    step; or
//  - scalar: the scalars as read, interpolated, then classified by the TF itself at each
//    sample (post-classification, the truth of every scalar encoding, pre-integrated or
//    not: the values the window and quantisation would change are not used), shaded with
//    the gradient of the interpolated field by central differences one voxel apart, and
//    projected (MIP, MinIP, average) for the other blend modes.
#pragma once
#include <vector>

#include "classify/scalar_window.h"
#include "classify/transfer_function.h"
#include "render/camera.h"
#include "render/render_modes.h"
#include "render/slice_geometry.h"
#include "util/worker_pool.h"
#include "volume/rgba_volume.h"
#include "volume/volume.h"

namespace voltex {

struct ReferenceVolume {
    const RgbaVolume* rgba = nullptr;      // pre-classified texels of the box...
    bool straight = false;                 // ...straight colour, premultiplied after filtering (bc3)
    const Volume* scalars = nullptr;       // ...or the scalars of the whole volume
    const TransferFunction* tf = nullptr;  // scalar volumes
    // With scalars: classify at the voxels, in double precision, and interpolate the
    // premultiplied colour (the truth of pre-classified encodings) instead of classifying the
    // interpolated scalar.
    bool classify_at_voxels = false;
    ValueRange range;                      // of the scalars: what a normalized TF spans
    ScalarWindow window;                   // the projections' display clamps to it
    SliceBox box;
};

struct ReferenceSettings {
    double step = 0.05;     // ray-marching step, world units
    double delta0 = 1;      // opacity reference length, world units
    glm::dvec3 background{0.0};
    BlendMode blend = BlendMode::Composite;
    Shading shading;
    std::optional<WindowLevel> window_level;
    std::vector<ClipPlane> clip_planes;  // samples outside any of them are skipped
    bool cap_clip_planes = false;        // composite: each plane's section where it cuts, opaque
    std::optional<ClipPlane> section;    // a section view: the scalar where each ray meets it
};

struct ReferenceImage {
    uint32_t width = 0, height = 0;
    std::vector<double> rgb;  // 3 per pixel, row 0 at the top, display values in [0, 1]
};

// Boxes that overlap are sampled in the order given at every step.
ReferenceImage render_reference(const std::vector<ReferenceVolume>& volumes, const Camera& cam,
                                const ReferenceSettings& settings, WorkerPool& pool);

// Trilinear sample of premultiplied RGBA (components in [0, 1]) at texture coordinate t.
glm::dvec4 sample_trilinear(const RgbaVolume& v, glm::dvec3 t);
// Trilinear sample of the scalars at texture coordinate t (double precision).
double sample_trilinear(const Volume& v, glm::dvec3 t);

}  // namespace voltex

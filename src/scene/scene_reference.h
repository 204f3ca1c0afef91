// The CPU reference of a prepared scene: each volume's truth under the scene's camera and
// modes, and the comparison of a rendered picture with it.
#pragma once
#include <vector>

#include "render/reference_renderer.h"
#include "scene/prepared_scene.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {

// What a pre-classified volume (rgba8, bc3) is compared with. A scalar encoding's truth is
// always its scalars and TF, classified at each sample.
enum class ReferenceTruth {
    // The TF evaluated at the voxels in double precision: what the user asked to see, so the
    // error includes the classification's 8-bit rounding (rendering error as a user meets it:
    // render --reference, tradeoff, bench).
    Exact,
    // The classified bytes before encoding (classify()): isolates the encoding and the
    // renderer from the classification (tests of the renderer's correctness).
    Texels,
};

std::vector<ReferenceVolume> reference_volumes(const PreparedScene& scene, ReferenceTruth truth = ReferenceTruth::Exact);

// The reference at `step_voxels` (voxels of the finest volume). Throws voltex::Error for a
// volume without a truth (a scalar KTX2 texture: its scalars are not kept).
ReferenceImage render_scene_reference(const PreparedScene& scene, const Camera& cam, double step_voxels,
                                      WorkerPool& pool, ReferenceTruth truth = ReferenceTruth::Exact);

// PSNR, RMSE, max, SSIM and the per-channel bias of `picture` against the reference.
ImageDiff compare_with_reference(const Rgba8Image& picture, const ReferenceImage& ref);

}  // namespace voltex

// The CPU reference of a prepared scene: each volume's truth (its classified voxels for a
// pre-classified encoding, its scalars and TF for a scalar one) under the scene's camera and
// modes, and the comparison of a rendered picture with it.
#pragma once
#include <vector>

#include "render/reference_renderer.h"
#include "scene/prepared_scene.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {

std::vector<ReferenceVolume> reference_volumes(const PreparedScene& scene);

// The reference at `step_voxels` (voxels of the finest volume). Throws voltex::Error for a
// volume without a truth (a scalar KTX2 texture: its scalars are not kept).
ReferenceImage render_scene_reference(const PreparedScene& scene, const Camera& cam, double step_voxels,
                                      WorkerPool& pool);

// PSNR, RMSE, max, SSIM and the per-channel bias of `picture` against the reference.
ImageDiff compare_with_reference(const Rgba8Image& picture, const ReferenceImage& ref);

}  // namespace voltex

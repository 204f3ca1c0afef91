#include "viewer/viewer_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "classify/classify.h"
#include "gpu/texture_upload.h"
#include "scene/gpu_scene.h"
#include "volume/read_volume.h"
#include "volume/resample.h"
#include "volume/volume_info.h"

namespace voltex {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The same rescale as prepare_volume's (prepared_scene.cpp keeps its copy private).
void rescale(Volume& v, double slope, double intercept) {
    if (slope == 1 && intercept == 0) return;
    for (float& x : v.values) x = float(slope * x + intercept);
    bool integral = slope == std::floor(slope) && intercept == std::floor(intercept);
    if (!integral) v.type = VoxelType::F32;
}

// Integer data with fewer distinct values than bins would leave every other bin empty (a
// comb); one bin per value then.
int histogram_bins(const Volume& v, ValueRange range) {
    const double span = double(range.max) - double(range.min);
    if (v.type != VoxelType::F32 && span + 1 < kHistogramBins) return std::max(1, int(span) + 1);
    return kHistogramBins;
}

// The part of a prepared volume that bounds and budget checks read; no voxels.
PreparedVolume outline(const ViewerVolume& v) {
    PreparedVolume pv;
    pv.spec = v.spec;
    pv.dims = v.dims;
    pv.spacing = v.spacing;
    pv.box.unit_to_world = v.unit_to_world;
    return pv;
}

// The scalars for classifying again: read, resampled and rescaled as prepare_scene and
// prepare_volume do it before they classify (a second read: PreparedVolume keeps only the
// classified voxels). The viewer tests compare against `voltex render` after TF edits, so a
// divergence shows there; a dims mismatch is caught here.
void load_scalars(ViewerVolume& v) {
    if (ends_with(v.spec.path, ".ktx2")) {
        v.not_editable = "a pre-classified KTX2 texture: its TF and encoding are baked in";
        return;
    }
    Volume vol = read_volume(v.spec.path, ReadOptions{v.spec.raw, v.spec.series, {}});
    if (v.spec.resample) vol = resample_trilinear(vol, *v.spec.resample);
    rescale(vol, v.spec.rescale_slope, v.spec.rescale_intercept);
    if (vol.dims != v.dims) {
        v.not_editable = "its file read again gives other dims than the volume shown";
        return;
    }
    v.range = value_range(vol);
    v.histogram = histogram(vol, histogram_bins(vol, v.range), v.range);
    v.scalar = std::move(vol);
}

}  // namespace

ViewerScene load_viewer_scene(VulkanContext& ctx, const Scene& scene, WorkerPool& pool) {
    ViewerScene s;
    s.scene = scene;
    s.max_image_dim = ctx.max_image_dim_3d();
    // prepare_scene leaves hidden volumes out; the viewer prepares them too, so that their
    // checkbox can show them.
    Scene all = scene;
    for (VolumeSpec& v : all.volumes) v.visible = true;
    PrepareOptions options;
    options.max_image_dim = s.max_image_dim;
    PreparedScene prepared = prepare_scene(all, pool, options);

    std::vector<EncodedVolume> encoded;
    for (std::size_t i = 0; i < prepared.volumes.size(); ++i) {
        PreparedVolume& pv = prepared.volumes[i];
        ViewerVolume v;
        v.spec = pv.spec;
        v.visible = scene.volumes[i].visible;
        v.wanted_encoding = pv.spec.encoding;
        v.dims = pv.dims;
        v.spacing = pv.spacing;
        v.unit_to_world = pv.box.unit_to_world;
        v.tf = pv.tf;
        load_scalars(v);
        encoded.push_back({pv.tf, pv.spec.encoding, pv.spec.quality, pv.plan.size(), std::move(pv.bricks), 0, 0});
        s.volumes.push_back(std::move(v));
    }

    // Bounds over the visible volumes, as prepare_scene computes them; the budget check over
    // all (hidden ones are uploaded too), as upload_scene makes it (texture dims and
    // encodings are all that check_scene_fits reads).
    PreparedScene visible, everything;
    visible.scene = everything.scene = scene;
    for (std::size_t i = 0; i < s.volumes.size(); ++i) {
        PreparedVolume pv = outline(s.volumes[i]);
        for (const PreparedBrick& b : encoded[i].bricks)
            pv.bricks.push_back({b.plan, {b.texture.encoding, b.texture.dims, {}}, b.box});
        if (s.volumes[i].visible) visible.volumes.push_back(pv);
        everything.volumes.push_back(std::move(pv));
    }
    update_bounds(visible);
    check_scene_fits(ctx, everything);
    s.centre = visible.centre;
    s.radius = visible.radius;
    s.delta0 = visible.delta0;
    for (std::size_t i = 0; i < s.volumes.size(); ++i) upload_volume(ctx, s, i, std::move(encoded[i]));
    return s;
}

EncodeSource encode_source(const ViewerScene& s, std::size_t volume) {
    const ViewerVolume& v = s.volumes.at(volume);
    return {v.not_editable.empty() ? &v.scalar : nullptr, v.spec, v.unit_to_world, s.max_image_dim};
}

std::optional<EncodedVolume> classify_and_encode(const EncodeSource& src, const TransferFunction& tf,
                                                 Encoding encoding, Bc3Quality quality, WorkerPool& pool,
                                                 const CancelToken* cancel, const StageProgress& progress) {
    auto cancelled = [&] { return cancel && cancel->is_cancelled(); };
    auto t0 = std::chrono::steady_clock::now();
    if (progress) progress("classifying", 0);
    RgbaVolume rgba = classify(*src.scalar, tf, pool);
    if (cancelled()) return std::nullopt;
    std::vector<BrickPlan> plan = plan_bricks(src.scalar->dims, src.spec.bricking, src.max_image_dim);
    mark_empty_bricks(plan, rgba);

    EncodedVolume out;
    out.tf = tf;
    out.encoding = encoding;
    out.quality = quality;
    out.bricks_planned = plan.size();
    out.classify_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::size_t total = 0, done = 0;
    for (const BrickPlan& p : plan) total += p.empty ? 0 : 1;
    const bool whole = plan.size() == 1;  // as reencode: the whole volume needs no extract
    for (const BrickPlan& p : plan) {
        if (p.empty) continue;
        ProgressFn on_chunk;
        if (progress)
            on_chunk = [&](std::size_t d, std::size_t n) {
                progress("encoding", (double(done) + (n ? double(d) / double(n) : 1.0)) / double(total));
            };
        PreparedBrick b;
        b.plan = p;
        b.box = brick_box(src.unit_to_world, src.scalar->dims, p);
        auto tex = whole ? encode_texture(rgba, encoding, quality, pool, cancel, on_chunk)
                         : encode_texture(extract_brick(rgba, p), encoding, quality, pool, cancel, on_chunk);
        if (!tex) return std::nullopt;
        b.texture = std::move(*tex);
        out.bricks.push_back(std::move(b));
        ++done;
    }
    out.encode_ms = ms_since(t0);
    return out;
}

void upload_volume(VulkanContext& ctx, ViewerScene& s, std::size_t volume, EncodedVolume&& enc) {
    vkDeviceWaitIdle(ctx.device());  // the old images may still be read by the last frame
    ViewerVolume& v = s.volumes.at(volume);
    v.images.clear();  // before the new ones: the peak stays at one copy
    v.images.reserve(enc.bricks.size());  // draw boxes point into this vector
    for (std::size_t k = 0; k < enc.bricks.size(); ++k) {
        EncodedTexture& t = enc.bricks[k].texture;
        std::string purpose = "viewer volume " + std::to_string(volume) + " brick " + std::to_string(k) + " '" +
                              v.spec.path + "' (" + encoding_name(t.encoding) + ")";
        v.images.push_back(upload_volume_texture(ctx, t, purpose));
        t.bytes = {};  // on the device now
    }
    v.device_bytes_as.clear();
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3})
        for (const PreparedBrick& b : enc.bricks)
            v.device_bytes_as[e] += image_requirements(ctx, volume_image_desc(e, b.plan.image_dims)).size;
    v.bricks = std::move(enc.bricks);
    v.bricks_planned = enc.bricks_planned;
    v.spec.encoding = enc.encoding;
    v.spec.quality = enc.quality;
}

std::vector<DrawBox> draw_boxes(const ViewerScene& s) {
    std::vector<DrawBox> boxes;
    for (const ViewerVolume& v : s.volumes) {
        if (!v.visible) continue;
        for (std::size_t k = 0; k < v.images.size(); ++k) boxes.push_back({&v.images[k], v.bricks[k].box});
    }
    return boxes;
}

std::map<Encoding, uint64_t> texture_bytes_by_encoding(const MemoryLedger& ledger) {
    std::map<Encoding, uint64_t> out;
    for (const LedgerEntry& e : ledger.entries()) {
        if (e.kind != MemoryKind::VolumeTexture) continue;
        for (Encoding enc : {Encoding::Rgba8, Encoding::Bc3}) {
            if (ends_with(e.purpose, std::string("(") + encoding_name(enc) + ")")) out[enc] += e.bytes;
        }
    }
    return out;
}

}  // namespace voltex

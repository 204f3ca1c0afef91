#include "scene/prepared_scene.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "classify/classify.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void apply_rescale(Volume& v, double slope, double intercept) {
    if (slope == 1 && intercept == 0) return;
    for (float& x : v.values) x = float(slope * x + intercept);
    // Integral slope and intercept keep integer values integer: keep the type so that
    // classification can still use its exact lookup table.
    bool integral = slope == std::floor(slope) && intercept == std::floor(intercept);
    if (!integral) v.type = VoxelType::F32;
}

}  // namespace

glm::dmat4 volume_unit_to_world(const VolumeSpec& spec, const std::array<uint32_t, 3>& dims,
                                const std::array<double, 3>& spacing) {
    glm::dvec3 size(dims[0] * spacing[0], dims[1] * spacing[1], dims[2] * spacing[2]);
    glm::dmat4 m(1.0);
    m = glm::translate(m, spec.translate);
    if (spec.rotate_deg != 0)
        m = glm::rotate(m, glm::radians(spec.rotate_deg), glm::normalize(spec.rotate_axis));
    m = glm::scale(m, spec.scale);
    m = glm::scale(m, size);
    m = glm::translate(m, glm::dvec3(-0.5));
    return m;
}

void reencode(PreparedVolume& v, Encoding e, Bc3Quality q, WorkerPool& pool) {
    auto t0 = std::chrono::steady_clock::now();
    const bool whole = v.plan.size() == 1;
    v.bricks.clear();
    for (const BrickPlan& plan : v.plan) {
        if (plan.empty) continue;  // not encoded, not uploaded, not drawn
        PreparedBrick b;
        b.plan = plan;
        b.box = brick_box(v.box.unit_to_world, v.dims, plan);
        b.texture = whole ? *encode_texture(v.rgba, e, q, pool)
                          : *encode_texture(extract_brick(v.rgba, plan), e, q, pool);
        v.bricks.push_back(std::move(b));
    }
    v.spec.encoding = e;
    v.spec.quality = q;
    v.times.encode_ms = ms_since(t0);
}

uint64_t skipped_brick_bytes(const PreparedVolume& v) {
    uint64_t bytes = 0;
    for (const BrickPlan& p : v.plan)
        if (p.empty) bytes += encoded_size(v.spec.encoding, p.image_dims);
    return bytes;
}

uint64_t border_bytes(const PreparedVolume& v) {
    uint64_t images = 0, interiors = 0;
    for (const BrickPlan& p : v.plan) {
        images += encoded_size(v.spec.encoding, p.image_dims);
        interiors += encoded_size(v.spec.encoding, p.interior_dims);
    }
    return images - interiors;
}

PreparedVolume prepare_volume(const VolumeSpec& spec, Volume vol, WorkerPool& pool,
                              const PrepareOptions& options) {
    PreparedVolume pv;
    pv.spec = spec;
    apply_rescale(vol, spec.rescale_slope, spec.rescale_intercept);
    pv.dims = vol.dims;
    pv.spacing = vol.spacing;
    pv.type = vol.type;
    auto t0 = std::chrono::steady_clock::now();
    pv.tf = load_transfer_function(spec.tf.empty() ? default_tf_for(vol.type) : spec.tf);
    pv.rgba = classify(vol, pv.tf, pool);
    pv.times.classify_ms = ms_since(t0);
    pv.box.unit_to_world = volume_unit_to_world(spec, vol.dims, vol.spacing);
    pv.plan = plan_bricks(vol.dims, spec.bricking, options.max_image_dim);
    mark_empty_bricks(pv.plan, pv.rgba);
    if (options.encode) reencode(pv, spec.encoding, spec.quality, pool);
    return pv;
}

void update_bounds(PreparedScene& s) {
    if (s.volumes.empty()) throw Error(s.scene.source + ": the scene has no visible volume");
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    s.delta0 = std::numeric_limits<double>::max();
    s.times = {};
    for (const PreparedVolume& pv : s.volumes) {
        for (int i = 0; i < 8; ++i) {
            glm::dvec3 c(pv.box.unit_to_world * glm::dvec4(i & 1, (i >> 1) & 1, (i >> 2) & 1, 1.0));
            lo = glm::min(lo, c);
            hi = glm::max(hi, c);
        }
        for (int a = 0; a < 3; ++a) s.delta0 = std::min(s.delta0, pv.spacing[a] * pv.spec.scale[a]);
        s.times.read_ms += pv.times.read_ms;
        s.times.classify_ms += pv.times.classify_ms;
        s.times.encode_ms += pv.times.encode_ms;
    }
    s.centre = (lo + hi) / 2.0;
    s.radius = glm::length(hi - lo) / 2.0;
}

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool, const PrepareOptions& options) {
    PreparedScene out;
    out.scene = scene;
    for (const VolumeSpec& spec : scene.volumes) {
        if (!spec.visible) continue;  // nothing is read or encoded that the scene cannot show
        auto t0 = std::chrono::steady_clock::now();
        Volume vol = read_volume(spec.path, spec.raw ? &*spec.raw : nullptr);
        if (spec.resample) vol = resample_trilinear(vol, *spec.resample);
        double read_ms = ms_since(t0);
        PreparedVolume pv = prepare_volume(spec, std::move(vol), pool, options);
        pv.times.read_ms = read_ms;
        out.volumes.push_back(std::move(pv));
    }
    update_bounds(out);
    return out;
}

}  // namespace voltex

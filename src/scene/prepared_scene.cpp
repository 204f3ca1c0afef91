#include "scene/prepared_scene.h"

#include <chrono>
#include <iostream>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "classify/classify.h"
#include "codec/ktx2.h"
#include "codec/texture_cache.h"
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
    v.cache_hits = 0;
    for (const BrickPlan& plan : v.plan) {
        if (plan.empty) continue;  // not encoded, not uploaded, not drawn
        PreparedBrick b;
        b.plan = plan;
        b.box = brick_box(v.box.unit_to_world, v.dims, plan);
        std::string key;
        if (!v.cache_dir.empty() && !v.identity.empty()) {
            key = hash_hex(v.identity + "|" + encoding_name(e) + "|" + quality_name(q) + "|" +
                           dims_text(std::array<int64_t, 3>{plan.image_origin[0], plan.image_origin[1],
                                                            plan.image_origin[2]}) +
                           "|" + dims_text(plan.image_dims));
            CacheResult hit = cache_load(v.cache_dir, key, e, plan.image_dims);
            if (!hit.problem.empty()) std::cerr << "voltex: " << hit.problem << "\n";
            if (hit.texture) {
                b.texture = std::move(*hit.texture);
                ++v.cache_hits;
                v.bricks.push_back(std::move(b));
                continue;
            }
        }
        b.texture = whole ? *encode_texture(v.rgba, e, q, pool)
                          : *encode_texture(extract_brick(v.rgba, plan), e, q, pool);
        if (!key.empty()) cache_store(v.cache_dir, key, b.texture);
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
    pv.cache_dir = options.cache_dir;
    if (!vol.source.empty())
        pv.identity = file_identity(vol.source) + "|" + transfer_function_to_json(pv.tf) + "|" +
                      std::to_string(spec.rescale_slope) + "|" + std::to_string(spec.rescale_intercept) + "|" +
                      (spec.resample ? dims_text(*spec.resample) : "-") + "|" + dims_text(vol.dims);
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

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A volume already classified and encoded by `voltex compress`: used as it is when it fits
// one image and the scene wants its encoding; otherwise decoded and encoded again.
PreparedVolume prepare_ktx2_volume(const VolumeSpec& spec, WorkerPool& pool, const PrepareOptions& options) {
    std::map<std::string, std::string> kv;
    EncodedTexture tex = read_ktx2(spec.path, &kv);
    PreparedVolume pv;
    pv.spec = spec;
    pv.dims = tex.dims;
    pv.type = VoxelType::U8;
    pv.spacing = {1, 1, 1};
    if (auto it = kv.find("voltex.spacing"); it != kv.end())
        if (std::sscanf(it->second.c_str(), "%lf,%lf,%lf", &pv.spacing[0], &pv.spacing[1], &pv.spacing[2]) != 3 ||
            !(pv.spacing[0] > 0 && pv.spacing[1] > 0 && pv.spacing[2] > 0))
            throw file_error(spec.path, "key 'voltex.spacing' is not three positive numbers");
    pv.tf.name = kv.count("voltex.tf") ? kv["voltex.tf"] : "(baked into " + spec.path + ")";
    pv.rgba = decode_texture(tex, pool);
    pv.box.unit_to_world = volume_unit_to_world(spec, pv.dims, pv.spacing);
    pv.plan = plan_bricks(pv.dims, spec.bricking, options.max_image_dim);
    mark_empty_bricks(pv.plan, pv.rgba);
    if (options.encode) {
        if (pv.plan.size() == 1 && tex.encoding == spec.encoding) {
            pv.spec.quality = kv.count("voltex.quality") ? parse_quality(kv["voltex.quality"]).value_or(spec.quality)
                                                         : spec.quality;
            if (!pv.plan[0].empty)
                pv.bricks.push_back({pv.plan[0], std::move(tex), brick_box(pv.box.unit_to_world, pv.dims, pv.plan[0])});
        } else {
            std::cerr << "voltex: " << spec.path << ": re-encoding the decoded texture (bricks or another encoding)\n";
            reencode(pv, spec.encoding, spec.quality, pool);
        }
    }
    pv.spec.encoding = tex.encoding == spec.encoding || !options.encode ? tex.encoding : spec.encoding;
    return pv;
}

}  // namespace

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool, const PrepareOptions& options) {
    PreparedScene out;
    out.scene = scene;
    for (const VolumeSpec& spec : scene.volumes) {
        if (!spec.visible) continue;  // nothing is read or encoded that the scene cannot show
        auto t0 = std::chrono::steady_clock::now();
        if (ends_with(spec.path, ".ktx2")) {
            PreparedVolume pv = prepare_ktx2_volume(spec, pool, options);
            pv.times.read_ms = ms_since(t0);
            out.volumes.push_back(std::move(pv));
            continue;
        }
        Volume vol = read_volume(spec.path, ReadOptions{spec.raw, spec.series, {}});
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

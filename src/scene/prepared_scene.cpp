#include "scene/prepared_scene.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <limits>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "classify/classify.h"
#include "classify/scalar_fields.h"
#include "codec/texture_sink.h"
#include "codec/ktx2.h"
#include "codec/texture_cache.h"
#include "scene/slab_encoding.h"
#include "util/process_memory.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The scene's rescale after the file's own: a transform beside the samples, never a copy.
void apply_rescale(Volume& v, double slope, double intercept) {
    v.rescale = {slope * v.rescale.slope, slope * v.rescale.intercept + intercept};
}

Region image_region(const BrickPlan& p) { return {p.image_origin, p.image_dims}; }

// Which bricks a scalar encoding skips. Headless: the ones the TF shows nothing of (the
// filtered values of an image lie within its minimum and maximum). For TF edits: only the
// ones whose values all lie beyond one end of the window, where any TF that fits the
// window is transparent. With the volume's scalar summary, each brick's range is folded from
// it (summarised_region_range: the same values, reading only the partial blocks at the
// brick's faces) instead of a scan of the whole brick.
void mark_empty_scalar_bricks(std::vector<BrickPlan>& plan, const PreparedVolume& v, const TransferFunction& tf,
                              const ScalarWindow& w, bool for_tf_edits, WorkerPool& pool,
                              const OccupancySummary* summary = nullptr) {
    for (BrickPlan& b : plan) {
        ValueRange r = summary ? summarised_region_range(v.scalars, *summary, image_region(b), &pool)
                               : region_range(v.scalars, image_region(b), &pool);
        b.value_min = r.min, b.value_max = r.max;
        if (for_tf_edits)
            b.empty = (r.max <= w.lo && !any_visible(tf, v.range, r.min, r.max)) ||
                      (r.min >= w.hi && !any_visible(tf, v.range, r.min, r.max));
        else
            b.empty = !any_visible(tf, v.range, r.min, r.max);
    }
}

// Throws when the bricks left non-empty need more than options.texture_budget bytes as `e`.
void check_texture_budget(const PreparedVolume& v, const std::vector<BrickPlan>& plan, Encoding e,
                          const PrepareOptions& options) {
    if (!options.texture_budget) return;
    uint64_t need = 0;
    for (const BrickPlan& p : plan)
        if (!p.empty || !options.skip_empty) need += encoded_size(e, p.image_dims);
    if (need > options.texture_budget)
        throw file_error(v.spec.path, std::string(encoding_name(e)) + " textures of dims " + dims_text(v.dims) +
                                          " need " + std::to_string(need) + " bytes of device memory, more than the " +
                                          std::to_string(options.texture_budget) +
                                          " the device heap has left for them; refused before classifying or "
                                          "encoding (bc4 takes 1/8 of rgba8's bytes, or resample smaller)");
}

// What decides a brick's texels: the volume, the encoding and quality, the TF (baked into
// pre-classified texels) or the window (scalar texels), and where the brick is.
std::string cache_key(const PreparedVolume& v, const TextureRequest& req, const ScalarWindow& w, const BrickPlan& p) {
    char win[96];
    std::snprintf(win, sizeof win, "%.17g,%.17g", w.lo, w.hi);
    const std::string decides = is_scalar(req.encoding) ? std::string("window ") + win : transfer_function_to_json(req.tf);
    // The version prefix changes whenever texels of a key change meaning.
    return hash_hex("v3|" + v.identity + "|" + decides + "|" + encoding_name(req.encoding) + "|" +
                    quality_name(req.quality) + "|" +
                    dims_text(std::array<int64_t, 3>{p.image_origin[0], p.image_origin[1], p.image_origin[2]}) + "|" +
                    dims_text(p.image_dims));
}

// One brick's texture from the volume's scalars or classified texels (`straight`: the
// straight-colour texels bc3 encodes).
std::optional<EncodedTexture> encode_brick(const PreparedVolume& v, const VolumeTextures& t, const RgbaVolume* straight,
                                           const BrickPlan& p, bool whole, WorkerPool& pool,
                                           const CancelToken* cancel, const ProgressFn& progress,
                                           TextureSink* sink, const std::string& purpose) {
    switch (t.encoding) {
    case Encoding::Rgba8:
    case Encoding::Bc3: {
        const RgbaVolume& texels = t.encoding == Encoding::Bc3 ? *straight : t.rgba;
        return whole ? encode_texture(texels, t.encoding, t.quality, pool, cancel, progress)
                     : encode_texture(extract_brick(texels, p), t.encoding, t.quality, pool, cancel, progress);
    }
    case Encoding::Bc3Gradient:  // slab by slab: no whole-brick texel copy on the host
        return encode_gradient_region(v.scalars, image_region(p), t.window, v.range, t.gradient_scale, t.quality,
                                      pool, cancel, progress, sink, purpose);
    case Encoding::R8:
    case Encoding::R16:
    case Encoding::Bc4:
        return encode_scalar_region(v.scalars, image_region(p), t.window, t.encoding, t.quality, pool, cancel,
                                    progress, sink, purpose);
    }
    return std::nullopt;
}

int texel_bits(Encoding e) { return e == Encoding::R16 ? 16 : 8; }

// How rgba8 and bc3 bricks get their texels: cut from the volume classified whole
// (t.rgba and `straight`), or classified brick by brick and slab by slab (no whole-volume
// copy), which leaves out, as the brick's texels show, the bricks with no opacity when
// `skip_empty`.
enum class Texels { Whole, PerBrick };

// Encodes the non-empty bricks of `t.plan` (or loads them from the cache).
bool encode_bricks(const PreparedVolume& v, VolumeTextures& t, const TextureRequest& req, const RgbaVolume* straight,
                   WorkerPool& pool, const CancelToken* cancel, const StageProgress& progress,
                   Texels texels = Texels::Whole, bool skip_empty = true, TextureSink* sink = nullptr) {
    const bool whole = t.plan.size() == 1;
    const bool per_brick = texels == Texels::PerBrick && !is_scalar(t.encoding);
    std::size_t total = 0, done = 0;
    for (const BrickPlan& p : t.plan) total += p.empty ? 0 : 1;
    for (BrickPlan& plan : t.plan) {
        if (plan.empty) continue;  // not encoded, not uploaded, not drawn
        PreparedBrick b;
        b.plan = plan;
        b.box = brick_box(v.box.unit_to_world, v.dims, plan);
        std::string key;
        if (!v.cache_dir.empty() && !v.identity.empty()) {
            key = cache_key(v, req, t.window, plan);
            CacheResult hit = cache_load(v.cache_dir, key, t.encoding, plan.image_dims);
            if (!hit.problem.empty()) std::cerr << "voltex: " << hit.problem << "\n";
            if (hit.texture) {
                b.texture = std::move(*hit.texture);
                ++t.cache_hits;
                t.bricks.push_back(std::move(b));
                ++done;
                continue;
            }
        }
        ProgressFn on_chunk;
        if (progress)
            on_chunk = [&](std::size_t d, std::size_t n) {
                progress("encoding", (double(done) + (n ? double(d) / double(n) : 1.0)) / double(total));
            };
        // Textures made slab by slab may stream to the sink; a cached one keeps its bytes.
        TextureSink* to = key.empty() && (per_brick || is_scalar(t.encoding)) ? sink : nullptr;
        const std::string purpose = "brick " + std::to_string(t.bricks.size()) + " '" + v.spec.path + "' (" +
                                    encoding_name(t.encoding) + ")";
        std::optional<EncodedTexture> tex;
        if (per_brick) {
            bool shown = false;
            tex = encode_classified_region(v.scalars, image_region(plan), t.tf, v.range, t.encoding, t.quality, pool,
                                           &shown, cancel, on_chunk, to, purpose);
            if (tex && skip_empty && !shown) {
                plan.empty = true;  // what mark_empty_bricks finds in the whole classified volume
                if (to) to->drop();
                ++done;
                continue;
            }
        } else {
            tex = encode_brick(v, t, straight, plan, whole, pool, cancel, on_chunk, to, purpose);
        }
        if (!tex || (cancel && cancel->is_cancelled())) {
            if (to && tex) to->drop();
            return false;
        }
        if (to) to->end();
        b.texture = std::move(*tex);
        if (!key.empty()) cache_store(v.cache_dir, key, b.texture);
        t.bricks.push_back(std::move(b));
        ++done;
    }
    return true;
}

}  // namespace

glm::dmat4 volume_unit_to_world(const VolumeSpec& spec, const std::array<uint32_t, 3>& dims,
                                const std::array<double, 3>& spacing, glm::dvec3 crop_offset,
                                const std::optional<glm::dmat4>& index_to_patient, const std::string& source) {
    glm::dvec3 size(dims[0] * spacing[0], dims[1] * spacing[1], dims[2] * spacing[2]);
    glm::dmat4 m(1.0);
    m = glm::translate(m, spec.translate);
    if (spec.rotate_deg != 0)
        m = glm::rotate(m, glm::radians(spec.rotate_deg), glm::normalize(spec.rotate_axis));
    m = glm::scale(m, spec.scale);
    if (spec.placement == Placement::File) {
        if (!index_to_patient)
            throw file_error(source.empty() ? spec.path : source,
                             "placement \"file\": the file carries no world frame (no NIfTI sform or qform, NRRD "
                             "space directions or DICOM orientation); use placement \"centre\"");
        // Unit cube -> voxel index (voxel i's centre at index i) -> patient space.
        return m * *index_to_patient * glm::translate(glm::dmat4(1.0), glm::dvec3(-0.5)) *
               glm::scale(glm::dmat4(1.0), glm::dvec3(dims[0], dims[1], dims[2]));
    }
    m = glm::translate(m, crop_offset);
    m = glm::scale(m, size);
    m = glm::translate(m, glm::dvec3(-0.5));
    return m;
}

std::optional<VolumeTextures> make_textures(const PreparedVolume& v, const TextureRequest& req,
                                            const PrepareOptions& options, WorkerPool& pool,
                                            const CancelToken* cancel, const StageProgress& progress) {
    if (!v.editable())
        throw Error(v.spec.path + ": a pre-classified KTX2 texture cannot be classified again");
    auto cancelled = [&] { return cancel && cancel->is_cancelled(); };
    auto t0 = std::chrono::steady_clock::now();
    VolumeTextures t;
    t.encoding = req.encoding;
    t.quality = req.quality;
    t.tf = req.tf;
    t.plan = plan_bricks(v.dims, v.spec.bricking, options.max_image_dim);
    // Whoever keeps no scalars keeps no classified volume either (a headless render): then
    // rgba8 and bc3 are classified brick by brick, the same texels without the whole copy.
    const bool per_brick = !is_scalar(req.encoding) && options.encode && !options.keep_scalars;
    if (is_scalar(req.encoding)) {
        // Nothing to classify: the shader applies the TF. Only the window depends on it.
        t.window = scalar_window(req.tf, v.range, options.whole_range_window ? 16 : texel_bits(req.encoding));
        if (has_gradient(req.encoding)) t.gradient_scale = gradient_scale(v.scalars, v.range);
        t.occupancy = req.values_summary ? std::move(*req.values_summary) : summarise_values(v.scalars, pool);
        mark_empty_scalar_bricks(t.plan, v, req.tf, t.window, options.for_tf_edits, pool, &t.occupancy);
        if (options.encode) check_texture_budget(v, t.plan, req.encoding, options);
    } else {
        if (options.texture_budget && options.encode) {
            // Which bricks the TF shows is known from their value ranges before classifying, by
            // the scalar encodings' rule (an upper bound here: a brick whose opacity rounds to 0
            // everywhere counts as shown).
            std::vector<BrickPlan> shown = t.plan;
            mark_empty_scalar_bricks(shown, v, req.tf, t.window, false, pool);
            check_texture_budget(v, shown, req.encoding, options);
        }
        if (progress) progress("classifying", 0);
        if (per_brick) {
            // No classified copy of the whole volume: each brick is classified as it is encoded
            // (encode_bricks), and the occupancy summary slab by slab.
            t.occupancy = summarise_classified(v.scalars, req.tf, v.range, pool);
        } else {
            t.rgba = classify(v.scalars, req.tf, pool);
            if (cancelled()) return std::nullopt;
            mark_empty_bricks(t.plan, t.rgba);
            t.occupancy = summarise_alpha(t.rgba, pool);
        }
    }
    // bc3 encodes straight colour, classified from the scalars here and dropped once encoded.
    RgbaVolume straight;
    if (req.encoding == Encoding::Bc3 && options.encode && !per_brick) {
        straight = classify_straight(v.scalars, req.tf, pool);
        if (cancelled()) return std::nullopt;
    }
    if (!options.skip_empty)
        for (BrickPlan& p : t.plan) p.empty = false;
    t.classify_ms = ms_since(t0);
    t.peak_after_classify = resident_memory().peak;
    if (!options.encode) return t;
    t0 = std::chrono::steady_clock::now();
    if (!encode_bricks(v, t, req, &straight, pool, cancel, progress, per_brick ? Texels::PerBrick : Texels::Whole,
                       options.skip_empty, options.sink))
        return std::nullopt;
    t.encode_ms = ms_since(t0);
    t.peak_after_encode = resident_memory().peak;
    return t;
}

void reencode(PreparedVolume& v, Encoding e, Bc3Quality q, WorkerPool& pool) {
    PrepareOptions o;
    o.max_image_dim = 1u << 30;  // keep the bricks the volume has
    if (!v.textures.plan.empty()) {
        uint32_t largest = 0;
        for (const BrickPlan& p : v.textures.plan)
            for (uint32_t d : p.image_dims) largest = std::max(largest, d);
        o.max_image_dim = std::max(largest, 8u);
    }
    o.cache_dir = v.cache_dir;
    if (!v.editable()) {
        // A KTX2 volume: its classified texels are all there is; only pre-classified
        // encodings can be made from them.
        if (is_scalar(e)) throw Error(v.spec.path + ": a pre-classified texture cannot become " + encoding_name(e));
        auto t0 = std::chrono::steady_clock::now();
        VolumeTextures& t = v.textures;
        t.encoding = e, t.quality = q;
        t.bricks.clear();
        t.cache_hits = 0;
        const RgbaVolume straight = e == Encoding::Bc3 ? unpremultiply(t.rgba) : RgbaVolume{};
        encode_bricks(v, t, {e, q, t.tf}, &straight, pool, nullptr, {});
        t.encode_ms = ms_since(t0);
        v.times.encode_ms = t.encode_ms;
        return;
    }
    v.textures = *make_textures(v, {e, q, v.textures.tf}, o, pool);
    v.times.classify_ms = v.textures.classify_ms;
    v.times.encode_ms = v.textures.encode_ms;
}

uint64_t skipped_brick_bytes(const PreparedVolume& v) {
    uint64_t bytes = 0;
    for (const BrickPlan& p : v.textures.plan)
        if (p.empty) bytes += encoded_size(v.textures.encoding, p.image_dims);
    return bytes;
}

uint64_t border_bytes(const PreparedVolume& v) {
    uint64_t images = 0, interiors = 0;
    for (const BrickPlan& p : v.textures.plan) {
        images += encoded_size(v.textures.encoding, p.image_dims);
        interiors += encoded_size(v.textures.encoding, p.interior_dims);
    }
    return images - interiors;
}

PreparedVolume prepare_volume(const VolumeSpec& spec, Volume vol, const RenderSpec& render, WorkerPool& pool,
                              const PrepareOptions& options) {
    PreparedVolume pv;
    pv.spec = spec;
    // The crop, in the file's grid, comes before any resampling; the box it keeps stays
    // where it lay in the whole volume: its centre moves off the volume's by crop_offset.
    glm::dvec3 crop_offset(0.0);
    const auto shaped = std::chrono::steady_clock::now();
    if (spec.crop) {
        std::array<uint32_t, 3> begin{}, size{};
        for (int a = 0; a < 3; ++a) {
            const uint32_t end = spec.crop->end[a] == UINT32_MAX ? vol.dims[a] : spec.crop->end[a];  // open: to the end
            if (spec.crop->begin[a] >= end || end > vol.dims[a])
                throw file_error(vol.source.empty() ? spec.path : vol.source,
                                 "crop " + std::to_string(spec.crop->begin[a]) + ":" + std::to_string(end) +
                                     " on axis " + "xyz"[a] + " is outside the volume's " + std::to_string(vol.dims[a]) +
                                     " voxels (dims " + dims_text(vol.dims) + ")");
            begin[a] = spec.crop->begin[a];
            size[a] = end - begin[a];
            pv.spec.crop->end[a] = end;  // an open end resolved, for --stats
            crop_offset[a] = (begin[a] + size[a] / 2.0 - vol.dims[a] / 2.0) * vol.spacing[a];
        }
        vol = crop(vol, begin, size);
    }
    if (spec.resample) vol = resample_trilinear(vol, *spec.resample, &pool);
    const double shape_ms = ms_since(shaped);  // counted with reading: all before classification
    apply_rescale(vol, spec.rescale_slope, spec.rescale_intercept);
    check_finite_values(vol, &pool);
    pv.dims = vol.dims;
    pv.spacing = vol.spacing;
    pv.type = vol.type();
    // A scalar encoding summarises the values for its occupancy anyway: the range is taken from
    // that summary, one scan of the volume fewer (the 1024^3 CT's 2 GiB, the resampled CT's
    // 460 MiB), and the textures take the summary over.
    const Encoding encoding = resolve_encoding(spec, render);
    std::optional<OccupancySummary> values;
    double summary_ms = 0;
    if (is_scalar(encoding)) {
        const auto s0 = std::chrono::steady_clock::now();
        values = summarise_values(vol, pool);
        pv.range = summarised_range(*values);
        summary_ms = ms_since(s0);
    } else {
        pv.range = value_range(vol, &pool);
    }
    pv.box.unit_to_world =
        volume_unit_to_world(spec, vol.dims, vol.spacing, crop_offset, vol.index_to_patient, vol.source);
    pv.cache_dir = options.cache_dir;
    TransferFunction tf = load_transfer_function(spec.tf.empty() ? default_tf_for(vol) : spec.tf);
    if (!vol.source.empty())
        pv.identity = file_identity(vol.source) + "|" + std::to_string(spec.rescale_slope) + "|" +
                      std::to_string(spec.rescale_intercept) + "|" +
                      (spec.resample ? dims_text(*spec.resample) : "-") + "|" + dims_text(vol.dims) + "|" +
                      (spec.crop ? dims_text(spec.crop->begin) + "-" + dims_text(spec.crop->end) : "-");
    pv.scalars = std::move(vol);
    // A projection shows every value, transparent under the TF or not: no brick is empty.
    PrepareOptions o = options;
    if (render.blend != BlendMode::Composite) o.skip_empty = false;
    TextureRequest request{encoding, spec.quality, tf};
    if (values) request.values_summary = &*values;
    pv.textures = *make_textures(pv, request, o, pool);
    if (!options.keep_scalars) {
        pv.scalars.samples = std::vector<float>{};  // frees them (clear() would keep the capacity)
        pv.textures.rgba = RgbaVolume{};
    }
    pv.peaks.classify = pv.textures.peak_after_classify;
    pv.peaks.encode = pv.textures.peak_after_encode;
    pv.peaks.prepared = resident_memory().peak;
    pv.times.read_ms = shape_ms;
    pv.times.classify_ms = pv.textures.classify_ms + summary_ms;  // the summary is the scalar path's classification
    pv.times.encode_ms = pv.textures.encode_ms;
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

bool parse_pair(const std::map<std::string, std::string>& kv, const char* key, double& a, double& b) {
    auto it = kv.find(key);
    return it != kv.end() && std::sscanf(it->second.c_str(), "%lf,%lf", &a, &b) == 2 && std::isfinite(a) &&
           std::isfinite(b);
}

// A volume encoded by `voltex compress`: used as it is when it fits one image and the scene
// wants its encoding (or auto, for a scalar texture); a pre-classified one is otherwise
// decoded and encoded again. A scalar texture carries its window and value range, and the
// scene's TF applies to it.
PreparedVolume prepare_ktx2_volume(const VolumeSpec& spec, WorkerPool& pool, const PrepareOptions& options) {
    std::map<std::string, std::string> kv;
    bool premultiplied = false;
    if (spec.crop || spec.resample)
        throw file_error(spec.path, "a KTX2 texture is used as encoded: crop and resample need the volume file");
    EncodedTexture tex = read_ktx2(spec.path, &kv, &premultiplied);
    PreparedVolume pv;
    pv.spec = spec;
    pv.dims = tex.dims;
    pv.type = VoxelType::U8;
    pv.spacing = {1, 1, 1};
    if (auto it = kv.find("voltex.spacing"); it != kv.end())
        if (std::sscanf(it->second.c_str(), "%lf,%lf,%lf", &pv.spacing[0], &pv.spacing[1], &pv.spacing[2]) != 3 ||
            !(pv.spacing[0] > 0 && pv.spacing[1] > 0 && pv.spacing[2] > 0))
            throw file_error(spec.path, "key 'voltex.spacing' is not three positive numbers");
    pv.box.unit_to_world = volume_unit_to_world(spec, pv.dims, pv.spacing);
    VolumeTextures& t = pv.textures;
    t.encoding = tex.encoding;
    t.quality = kv.count("voltex.quality") ? parse_quality(kv["voltex.quality"]).value_or(spec.quality) : spec.quality;
    t.plan = plan_bricks(pv.dims, spec.bricking, options.max_image_dim);
    const bool wanted = !spec.encoding ? is_scalar(tex.encoding) : *spec.encoding == tex.encoding;
    if (is_scalar(tex.encoding)) {
        double lo = 0, hi = 0, rmin = 0, rmax = 0;
        if (!parse_pair(kv, "voltex.window", lo, hi) || !(hi > lo))
            throw file_error(spec.path, "a scalar texture needs key 'voltex.window' (two numbers, lo < hi)");
        if (!parse_pair(kv, "voltex.range", rmin, rmax) || rmax < rmin)
            throw file_error(spec.path, "a scalar texture needs key 'voltex.range' (two numbers, min <= max)");
        if (!wanted)
            throw file_error(spec.path, std::string("holds a ") + encoding_name(tex.encoding) +
                                            " texture; the scene asks for " +
                                            (spec.encoding ? encoding_name(*spec.encoding) : "auto") +
                                            ", and voltex does not re-encode scalar textures from a file");
        t.window = {lo, hi};
        pv.range = {float(rmin), float(rmax)};
        if (has_gradient(tex.encoding)) {
            auto it = kv.find("voltex.gradient_scale");
            if (it == kv.end() || std::sscanf(it->second.c_str(), "%lf", &t.gradient_scale) != 1 ||
                !(t.gradient_scale > 0))
                throw file_error(spec.path, "a bc3-gradient texture needs key 'voltex.gradient_scale' (a positive number)");
        }
        t.tf = load_transfer_function(spec.tf.empty() ? "grayscale" : spec.tf);
        if (t.plan.size() != 1)
            throw file_error(spec.path, "a scalar KTX2 texture renders as one brick; it needs no bricking");
        if (options.encode)
            t.bricks.push_back({t.plan[0], std::move(tex), brick_box(pv.box.unit_to_world, pv.dims, t.plan[0])});
        return pv;
    }
    t.tf.name = kv.count("voltex.tf") ? kv["voltex.tf"] : "(baked into " + spec.path + ")";
    // The truth of a pre-classified texture is premultiplied; bc3 holds straight colour,
    // except in files of older voltex versions, which are encoded again.
    const bool straight_bc3 = tex.encoding == Encoding::Bc3 && !premultiplied;
    t.rgba = straight_bc3 ? voltex::premultiply(decode_texture(tex, pool)) : decode_texture(tex, pool);
    mark_empty_bricks(t.plan, t.rgba);
    t.occupancy = summarise_alpha(t.rgba, pool);
    if (!options.encode) return pv;
    const bool usable = tex.encoding != Encoding::Bc3 || straight_bc3;
    if (usable && t.plan.size() == 1 && (wanted || !spec.encoding)) {
        if (!t.plan[0].empty)
            t.bricks.push_back({t.plan[0], std::move(tex), brick_box(pv.box.unit_to_world, pv.dims, t.plan[0])});
    } else {
        std::cerr << "voltex: " << spec.path << ": re-encoding the decoded texture ("
                  << (usable ? "bricks or another encoding" : "premultiplied BC3 of an older voltex") << ")\n";
        reencode(pv, spec.encoding.value_or(tex.encoding), spec.quality, pool);
    }
    return pv;
}

}  // namespace

std::vector<std::size_t> first_reads(const std::vector<VolumeSpec>& specs) {
    std::vector<std::size_t> first(specs.size());
    for (std::size_t i = 0; i < specs.size(); ++i) {
        first[i] = i;
        for (std::size_t j = 0; j < i; ++j)
            if (specs[j].path == specs[i].path && specs[j].series == specs[i].series && specs[j].raw == specs[i].raw) {
                first[i] = j;
                break;
            }
    }
    return first;
}

std::vector<ReadVolume> read_scene_volumes(const Scene& scene, WorkerPool& pool) {
    std::vector<ReadVolume> reads;
    std::vector<VolumeSpec> specs;
    for (const VolumeSpec& spec : scene.volumes)
        if (spec.visible) {  // nothing is read that the scene cannot show
            reads.push_back({spec, std::nullopt, 0, 0});
            specs.push_back(spec);
        }
    // A file named twice (the four-volume scene's CT head, as read and resampled) is
    // gunzipped and decoded once; the later volumes copy it, on the thread that read it while
    // the others still read (the copy's fresh pages cost 18 ms here, on one thread).
    const std::vector<std::size_t> first = first_reads(specs);
    std::vector<std::size_t> to_read;
    for (std::size_t i = 0; i < reads.size(); ++i)
        if (first[i] == i) to_read.push_back(i);
    // Reading is one thread's work per file (gunzip, decode), so files are read side by side,
    // one per worker. A failure is reported for the first failing volume in scene order,
    // whatever the threads' timing.
    std::vector<std::exception_ptr> failed(reads.size());
    pool.parallel_for(to_read.size(), 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
            const std::size_t i = to_read[k];
            ReadVolume& r = reads[i];
            try {
                auto t0 = std::chrono::steady_clock::now();
                if (!ends_with(r.spec.path, ".ktx2"))
                    r.volume = read_volume(r.spec.path, ReadOptions{r.spec.raw, r.spec.series, {}});
                r.read_ms = ms_since(t0);
                r.peak_after_read = resident_memory().peak;
                for (std::size_t j = i + 1; j < reads.size(); ++j) {
                    if (first[j] != i || !r.volume) continue;
                    auto c0 = std::chrono::steady_clock::now();
                    reads[j].volume = r.volume;
                    reads[j].read_ms = ms_since(c0);
                    reads[j].peak_after_read = resident_memory().peak;
                }
            } catch (...) {
                failed[i] = std::current_exception();
            }
        }
    });
    for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
    return reads;
}

PreparedScene prepare_scene(const Scene& scene, WorkerPool& pool, const PrepareOptions& options) {
    return prepare_scene(scene, read_scene_volumes(scene, pool), pool, options);
}

PreparedScene prepare_scene(const Scene& scene, std::vector<ReadVolume> reads, WorkerPool& pool,
                            const PrepareOptions& options) {
    PreparedScene out;
    out.scene = scene;
    Placement placement = scene.placement;
    if (placement == Placement::Auto) {
        const bool all_framed = std::all_of(reads.begin(), reads.end(),
                                            [](const ReadVolume& r) { return r.volume && r.volume->index_to_patient; });
        placement = reads.size() >= 2 && all_framed ? Placement::File : Placement::Centre;
    }
    for (ReadVolume& r : reads) {
        r.spec.placement = placement;
        if (!r.volume) {
            if (placement == Placement::File)
                throw file_error(r.spec.path, "placement \"file\": a KTX2 texture carries no world frame");
            auto t0 = std::chrono::steady_clock::now();
            PreparedVolume pv = prepare_ktx2_volume(r.spec, pool, options);
            pv.times.read_ms = r.read_ms + ms_since(t0);
            out.volumes.push_back(std::move(pv));
            continue;
        }
        PrepareOptions o = options;
        if (o.texture_budget) {  // what the volumes before this one left
            uint64_t taken = 0;
            for (const PreparedVolume& done : out.volumes)
                for (const PreparedBrick& b : done.textures.bricks)  // streamed bricks hold no bytes
                    taken += encoded_size(b.texture.encoding, b.texture.dims);
            o.texture_budget = taken < options.texture_budget ? options.texture_budget - taken : 1;
        }
        PreparedVolume pv = prepare_volume(r.spec, std::move(*r.volume), scene.render, pool, o);
        pv.times.read_ms += r.read_ms;
        pv.peaks.read = r.peak_after_read;
        out.volumes.push_back(std::move(pv));
    }
    update_bounds(out);
    return out;
}

}  // namespace voltex

#include "app/run_stats.h"

#include "util/atomic_file.h"

namespace voltex {
namespace {

uint64_t texture_bytes(const PreparedVolume& v) {
    uint64_t n = 0;
    for (const auto& b : v.textures.bricks) n += encoded_size(b.texture.encoding, b.texture.dims);  // streamed: no bytes
    return n;
}

}  // namespace

nlohmann::json scene_settings_json(const PreparedScene& scene) {
    const Scene& s = scene.scene;
    nlohmann::json j;
    j["scene"] = s.source;
    j["image"] = {{"width", s.render.width}, {"height", s.render.height}};
    j["spacing_voxels"] = s.render.spacing;
    j["spacing_world"] = s.render.spacing * scene.delta0;
    j["delta0_world"] = scene.delta0;
    j["framebuffer_asked"] = s.render.framebuffer ? framebuffer_name(*s.render.framebuffer) : "auto";
    j["blend"] = blend_name(s.render.blend);
    if (!s.render.clip_planes.empty()) {
        nlohmann::json planes = nlohmann::json::array();
        for (const ClipPlane& p : s.render.clip_planes) planes.push_back({p.x, p.y, p.z, p.w});
        j["clip_planes"] = planes;
    }
    j["preintegrated"] = s.render.preintegrated;
    j["shading"] = s.render.shading.enabled
                       ? nlohmann::json{{"ambient", s.render.shading.ambient}, {"diffuse", s.render.shading.diffuse},
                                        {"specular", s.render.shading.specular},
                                        {"shininess", s.render.shading.shininess}}
                       : nlohmann::json(false);
    j["camera"] = {{"azimuth", s.camera.azimuth_deg}, {"elevation", s.camera.elevation_deg},
                   {"zoom", s.camera.zoom}, {"fov", s.camera.fov_deg},
                   {"projection", s.camera.orthographic ? "orthographic" : "perspective"}};
    nlohmann::json vols = nlohmann::json::array();
    for (const auto& v : scene.volumes) {
        const VolumeTextures& t = v.textures;
        nlohmann::json jv = {{"path", v.spec.path},
                        {"dims", v.dims},
                        {"spacing", v.spacing},
                        {"type", voxel_type_name(v.type)},
                        {"tf", t.tf.name},
                        {"encoding", encoding_name(t.encoding)},
                        {"encoding_asked", v.spec.encoding ? encoding_name(*v.spec.encoding) : "auto"},
                        {"quality", quality_name(t.quality)},
                        {"placement", placement_name(v.spec.placement == Placement::Auto ? Placement::Centre
                                                                                          : v.spec.placement)},
                        {"texture_bytes", texture_bytes(v)},
                        {"bricks_total", t.plan.size()},
                        {"bricks_skipped_empty", t.plan.size() - t.bricks.size()},
                        {"bytes_saved_by_skipping", skipped_brick_bytes(v)},
                        {"border_bytes", border_bytes(v)},
                        {"cache_hits", t.cache_hits},
                        {"read_ms", v.times.read_ms},
                        {"classify_ms", v.times.classify_ms},
                        {"encode_ms", v.times.encode_ms}};
        if (v.spec.crop)
            jv["crop"] = {{v.spec.crop->begin[0], v.spec.crop->end[0]}, {v.spec.crop->begin[1], v.spec.crop->end[1]},
                          {v.spec.crop->begin[2], v.spec.crop->end[2]}};
        if (is_scalar(t.encoding)) {
            jv["window"] = {t.window.lo, t.window.hi};
            jv["window_rule"] = window_text(t.window, v.range);
        }
        vols.push_back(jv);
    }
    j["volumes"] = vols;
    return j;
}

nlohmann::json ledger_json(const MemoryLedger& ledger) {
    nlohmann::json entries = nlohmann::json::array();
    for (const auto& e : ledger.entries())
        entries.push_back({{"purpose", e.purpose}, {"kind", memory_kind_name(e.kind)}, {"bytes", e.bytes}});
    return {{"total_bytes", ledger.total()}, {"peak_bytes", ledger.peak()}, {"allocations", entries}};
}

void write_json_file(const std::string& path, const nlohmann::json& j) {
    write_file_atomically(path, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

}  // namespace voltex

#include "scene/scene.h"

#include <charconv>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "classify/transfer_function.h"
#include "util/assets.h"
#include "util/error.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

using json = nlohmann::json;

struct Reader {
    const std::string& source;

    Error fail(const std::string& field, const std::string& what) const {
        return file_error(source, "scene field '" + field + "': " + what);
    }
    double number(const json& j, const std::string& field) const {
        if (!j.is_number()) throw fail(field, "must be a number");
        double v = j.get<double>();
        if (!std::isfinite(v)) throw fail(field, "must be finite");
        return v;
    }
    glm::dvec3 vec3(const json& j, const std::string& field) const {
        if (j.is_number()) {
            double v = number(j, field);
            return glm::dvec3(v);
        }
        if (!j.is_array() || j.size() != 3) throw fail(field, "must be an array of 3 numbers");
        return {number(j[0], field), number(j[1], field), number(j[2], field)};
    }
    // A plane [nx, ny, nz, d] as four numbers (normalised by unit_clip_plane).
    glm::dvec4 plane(const json& j, const std::string& field) const {
        if (!j.is_array() || j.size() != 4) throw fail(field, "each plane must be [nx, ny, nz, d]");
        return {number(j[0], field), number(j[1], field), number(j[2], field), number(j[3], field)};
    }
    std::string string(const json& j, const std::string& field) const {
        if (!j.is_string()) throw fail(field, "must be a string");
        return j.get<std::string>();
    }
    // A whole number in [min, max], checked before any conversion (a double outside an integer
    // type's range converts with undefined behaviour).
    uint64_t whole(const json& j, const std::string& field, double min, double max) const {
        double v = number(j, field);
        if (v < min || v > max || std::floor(v) != v)
            throw fail(field, "must be a whole number from " + std::to_string(uint64_t(min)) + " to " +
                                  std::to_string(uint64_t(max)));
        return uint64_t(v);
    }
    uint32_t positive_int(const json& j, const std::string& field, double max) const {
        double v = number(j, field);
        if (v < 1 || v > max || std::floor(v) != v)
            throw fail(field, "must be a whole number from 1 to " + std::to_string(int64_t(max)));
        return uint32_t(v);
    }
    bool boolean(const json& j, const std::string& field) const {
        if (!j.is_boolean()) throw fail(field, "must be true or false");
        return j.get<bool>();
    }
    // true, false, or {"ambient": .., "diffuse": .., "specular": .., "shininess": ..} (on).
    Shading shading(const json& j, const std::string& field) const {
        Shading sh;
        if (j.is_boolean()) {
            sh.enabled = j.get<bool>();
            return sh;
        }
        only_keys(j, field, {"enabled", "ambient", "diffuse", "specular", "shininess"});
        sh.enabled = j.contains("enabled") ? boolean(j["enabled"], field + ".enabled") : true;
        auto unit = [&](const char* k, float& out) {
            if (!j.contains(k)) return;
            double v = number(j[k], field + "." + k);
            if (v < 0 || v > 1) throw fail(field + "." + k, "must lie in [0, 1]");
            out = float(v);
        };
        unit("ambient", sh.ambient);
        unit("diffuse", sh.diffuse);
        unit("specular", sh.specular);
        if (j.contains("shininess")) {
            double v = number(j["shininess"], field + ".shininess");
            if (v < 1 || v > 1000) throw fail(field + ".shininess", "must lie in [1, 1000]");
            sh.shininess = float(v);
        }
        return sh;
    }
    void only_keys(const json& j, const std::string& where, std::initializer_list<const char*> keys) const {
        if (!j.is_object()) throw fail(where, "must be an object");
        for (auto& [k, v] : j.items()) {
            bool known = false;
            for (const char* key : keys) known = known || k == key;
            if (!known) throw fail(where + "." + k, "unknown field");
        }
    }
};

std::string resolve(const std::string& base_dir, const std::string& p) {
    if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
    return (fs::path(base_dir) / p).lexically_normal().string();
}

VolumeSpec parse_volume(const Reader& r, const json& j, const std::string& where, const std::string& base) {
    r.only_keys(j, where, {"path", "series", "tf", "encoding", "quality", "rescale", "raw", "translate",
                           "rotate", "scale", "visible", "label", "bricks", "resample", "crop"});
    VolumeSpec v;
    if (!j.contains("path")) throw r.fail(where + ".path", "missing");
    v.path = resolve(base, r.string(j["path"], where + ".path"));
    if (j.contains("series")) {
        const json& s = j["series"];
        v.series = s.is_number() ? std::to_string(r.positive_int(s, where + ".series", 1e6))
                                 : r.string(s, where + ".series");
    }
    if (j.contains("tf")) {
        v.tf = r.string(j["tf"], where + ".tf");
        auto presets = preset_names();
        if (std::find(presets.begin(), presets.end(), v.tf) == presets.end()) v.tf = resolve(base, v.tf);
    }
    if (j.contains("encoding")) {
        const std::string name = r.string(j["encoding"], where + ".encoding");
        auto e = parse_encoding(name);
        if (!e && name != "auto") throw r.fail(where + ".encoding", "must be auto, " + encoding_names());
        v.encoding = e;
    }
    if (j.contains("quality")) {
        auto q = parse_quality(r.string(j["quality"], where + ".quality"));
        if (!q) throw r.fail(where + ".quality", "must be \"fast\", \"balanced\" or \"best\"");
        v.quality = *q;
    }
    if (j.contains("rescale")) {
        const json& s = j["rescale"];
        if (!s.is_array() || s.size() != 2) throw r.fail(where + ".rescale", "must be [slope, intercept]");
        v.rescale_slope = r.number(s[0], where + ".rescale");
        v.rescale_intercept = r.number(s[1], where + ".rescale");
        if (v.rescale_slope == 0) throw r.fail(where + ".rescale", "slope must not be 0");
    }
    if (j.contains("raw")) {
        const json& raw = j["raw"];
        r.only_keys(raw, where + ".raw", {"dims", "type", "endian", "spacing", "offset"});
        RawOptions o{};
        // "spacing" alone is how a TIFF stack gets its voxel size.
        const bool spacing_only = raw.size() == 1 && raw.contains("spacing");
        if (!spacing_only && (!raw.contains("dims") || !raw.contains("type")))
            throw r.fail(where + ".raw", "needs \"dims\" and \"type\"");
        if (!spacing_only) {
            const json& d = raw["dims"];
            if (!d.is_number() && (!d.is_array() || d.size() != 3))
                throw r.fail(where + ".raw.dims", "must be an array of 3 numbers");
            for (int a = 0; a < 3; ++a)
                o.dims[a] = int64_t(r.whole(d.is_number() ? d : d[a], where + ".raw.dims", 1, 4294967295.0));
            o.type = parse_voxel_type(r.string(raw["type"], where + ".raw.type"));
        }
        if (raw.contains("endian")) {
            std::string e = r.string(raw["endian"], where + ".raw.endian");
            if (e != "little" && e != "big") throw r.fail(where + ".raw.endian", "must be \"little\" or \"big\"");
            o.big_endian = e == "big";
        }
        if (raw.contains("spacing")) {
            glm::dvec3 s = r.vec3(raw["spacing"], where + ".raw.spacing");
            o.spacing = {s.x, s.y, s.z};
        }
        if (raw.contains("offset")) o.offset = r.whole(raw["offset"], where + ".raw.offset", 0, 9e15);
        v.raw = o;
    }
    if (j.contains("translate")) v.translate = r.vec3(j["translate"], where + ".translate");
    if (j.contains("scale")) {
        v.scale = r.vec3(j["scale"], where + ".scale");
        if (v.scale.x <= 0 || v.scale.y <= 0 || v.scale.z <= 0)
            throw r.fail(where + ".scale", "must be positive");
    }
    if (j.contains("rotate")) {
        const json& rot = j["rotate"];
        r.only_keys(rot, where + ".rotate", {"axis", "degrees"});
        if (rot.contains("axis")) v.rotate_axis = r.vec3(rot["axis"], where + ".rotate.axis");
        if (rot.contains("degrees")) v.rotate_deg = r.number(rot["degrees"], where + ".rotate.degrees");
        if (glm::length(v.rotate_axis) == 0) throw r.fail(where + ".rotate.axis", "must not be zero");
    }
    if (j.contains("crop")) {
        const json& c = j["crop"];
        const std::string f = where + ".crop";
        if (!c.is_array() || c.size() != 3) throw r.fail(f, "must be [[x0, x1], [y0, y1], [z0, z1]] (voxels, end excluded)");
        CropBox box;
        for (int a = 0; a < 3; ++a) {
            if (!c[a].is_array() || c[a].size() != 2) throw r.fail(f, "must be [[x0, x1], [y0, y1], [z0, z1]] (voxels, end excluded)");
            box.begin[a] = uint32_t(r.whole(c[a][0], f, 0, 65535));
            box.end[a] = uint32_t(r.whole(c[a][1], f, 1, 65536));
            if (box.end[a] <= box.begin[a]) throw r.fail(f, "each range must end after it begins");
        }
        v.crop = box;
    }
    if (j.contains("resample")) {
        glm::dvec3 d = r.vec3(j["resample"], where + ".resample");
        std::array<uint32_t, 3> dims{};
        for (int a = 0; a < 3; ++a) {
            if (d[a] < 1 || d[a] > 16384 || std::floor(d[a]) != d[a])
                throw r.fail(where + ".resample", "dims must be whole numbers from 1 to 16384");
            dims[a] = uint32_t(d[a]);
        }
        v.resample = dims;
    }
    if (j.contains("bricks")) {
        const json& b = j["bricks"];
        r.only_keys(b, where + ".bricks", {"size", "division"});
        auto axes = [&](const json& value, const std::string& f) {
            glm::dvec3 d = r.vec3(value, f);
            std::array<uint32_t, 3> out{};
            for (int a = 0; a < 3; ++a) {
                if (d[a] < 0 || d[a] > 65536 || std::floor(d[a]) != d[a]) throw r.fail(f, "must be whole numbers");
                out[a] = uint32_t(d[a]);
            }
            return out;
        };
        if (b.contains("size")) {
            v.bricking.image_size = axes(b["size"], where + ".bricks.size");
            for (uint32_t n : v.bricking.image_size)
                if (n % 4 != 0) throw r.fail(where + ".bricks.size", "brick image sizes must be multiples of 4");
        }
        if (b.contains("division")) {
            v.bricking.division = axes(b["division"], where + ".bricks.division");
            for (uint32_t n : v.bricking.division)
                if (n == 0) throw r.fail(where + ".bricks.division", "parts must be at least 1");
        }
    }
    if (j.contains("visible")) {
        if (!j["visible"].is_boolean()) throw r.fail(where + ".visible", "must be true or false");
        v.visible = j["visible"].get<bool>();
    }
    return v;
}

// A clip plane with a non-zero, finite normal, scaled to unit length.
ClipPlane unit_clip_plane(glm::dvec4 p, const std::string& source) {
    const double len = glm::length(glm::dvec3(p));
    if (!std::isfinite(len) || !std::isfinite(p.w) || len == 0)
        throw Error(source + ": a clip plane needs a non-zero normal and finite numbers");
    return p / len;
}

}  // namespace

const char* placement_name(Placement p) {
    switch (p) {
    case Placement::Auto: return "auto";
    case Placement::Centre: return "centre";
    case Placement::File: return "file";
    }
    return "?";
}

std::optional<Placement> parse_placement(const std::string& s) {
    for (Placement p : {Placement::Auto, Placement::Centre, Placement::File})
        if (s == placement_name(p)) return p;
    return std::nullopt;
}

CropBox parse_crop(const std::string& text, const std::string& source) {
    CropBox box;
    std::size_t begin = 0;
    int axis = 0;
    auto bad = [&] { return Error(source + ": expected X0:X1,Y0:Y1,Z0:Z1 (voxel ranges, end excluded), got '" + text + "'"); };
    for (; axis < 3; ++axis) {
        std::size_t end = text.find(',', begin);
        if ((end == std::string::npos) != (axis == 2)) throw bad();
        const std::string part = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
        const std::size_t colon = part.find(':');
        if (colon == std::string::npos) throw bad();
        auto bound = [&](const std::string& s, uint32_t fallback) -> uint32_t {
            if (s.empty()) return fallback;
            uint32_t v = 0;
            auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
            if (ec != std::errc() || ptr != s.data() + s.size()) throw bad();
            return v;
        };
        box.begin[axis] = bound(part.substr(0, colon), 0);
        box.end[axis] = bound(part.substr(colon + 1), UINT32_MAX);
        if (box.end[axis] <= box.begin[axis]) throw Error(source + ": each range must end after it begins, got '" + text + "'");
        begin = end + 1;
    }
    return box;
}

ClipPlane parse_clip_plane(const std::string& text, const std::string& source) {
    double v[4];
    std::size_t begin = 0;
    for (int i = 0; i < 4; ++i) {
        std::size_t end = text.find(',', begin);
        if ((end == std::string::npos) != (i == 3)) throw Error(source + ": expected NX,NY,NZ,D, got '" + text + "'");
        const std::string part = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
        auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v[i]);
        if (part.empty() || ec != std::errc() || ptr != part.data() + part.size())
            throw Error(source + ": expected NX,NY,NZ,D, got '" + text + "'");
        begin = end + 1;
    }
    return unit_clip_plane({v[0], v[1], v[2], v[3]}, source);
}

SectionSpec parse_section(const std::string& text, const std::string& source) {
    SectionSpec s;
    if (text == "sagittal") s.axis = 0;
    else if (text == "coronal") s.axis = 1;
    else if (text == "axial") s.axis = 2;
    else if (text.find(',') != std::string::npos) s.plane = parse_clip_plane(text, source);
    else throw Error(source + ": expected sagittal, coronal, axial or NX,NY,NZ,D, got '" + text + "'");
    return s;
}

void aim_at_section(const SectionSpec& s, CameraParams& cam) {
    if (s.axis < 0) return;
    cam.orthographic = true;
    // From the +x side, from -y (the front, in LPS patient space), from +z above.
    cam.azimuth_deg = s.axis == 0 ? 90 : 0;
    cam.elevation_deg = s.axis == 2 ? 90 : 0;
}

Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers too large for a double
        throw file_error(source, std::string("not valid JSON: ") + e.what());
    }
    Reader r{source};
    r.only_keys(j, "(top level)", {"volumes", "camera", "image", "render", "description", "placement"});
    Scene s;
    s.source = source;
    if (j.contains("placement")) {
        auto p = parse_placement(r.string(j["placement"], "placement"));
        if (!p) throw r.fail("placement", "must be \"auto\", \"centre\" or \"file\"");
        s.placement = *p;
    }
    if (!j.contains("volumes") || !j["volumes"].is_array() || j["volumes"].empty())
        throw r.fail("volumes", "must be a non-empty array");
    for (std::size_t i = 0; i < j["volumes"].size(); ++i)
        s.volumes.push_back(parse_volume(r, j["volumes"][i], "volumes[" + std::to_string(i) + "]", base_dir));
    if (j.contains("camera")) {
        const json& c = j["camera"];
        r.only_keys(c, "camera", {"azimuth", "elevation", "zoom", "fov", "projection", "pan"});
        if (c.contains("azimuth")) s.camera.azimuth_deg = r.number(c["azimuth"], "camera.azimuth");
        if (c.contains("elevation")) s.camera.elevation_deg = r.number(c["elevation"], "camera.elevation");
        if (c.contains("zoom")) s.camera.zoom = r.number(c["zoom"], "camera.zoom");
        if (c.contains("fov")) s.camera.fov_deg = r.number(c["fov"], "camera.fov");
        if (c.contains("pan")) s.camera.pan = r.vec3(c["pan"], "camera.pan");
        if (c.contains("projection")) {
            std::string p = r.string(c["projection"], "camera.projection");
            if (p != "perspective" && p != "orthographic")
                throw r.fail("camera.projection", "must be \"perspective\" or \"orthographic\"");
            s.camera.orthographic = p == "orthographic";
        }
    }
    if (j.contains("image")) {
        const json& im = j["image"];
        r.only_keys(im, "image", {"width", "height", "background"});
        if (im.contains("width")) s.render.width = r.positive_int(im["width"], "image.width", 16384);
        if (im.contains("height")) s.render.height = r.positive_int(im["height"], "image.height", 16384);
        if (im.contains("background")) s.render.background = glm::vec3(r.vec3(im["background"], "image.background"));
    }
    if (j.contains("render")) {
        const json& rd = j["render"];
        r.only_keys(rd, "render", {"spacing", "framebuffer", "threads", "budget", "device", "shading",
                                   "preintegrated", "blend", "window", "clip_planes", "cap_clip_planes", "section",
                                   "section_offset", "order", "termination", "termination_every", "steps_per_slice",
                                   "occupancy_cell"});
        if (rd.contains("spacing")) {
            s.render.spacing = r.number(rd["spacing"], "render.spacing");
            if (s.render.spacing <= 0) throw r.fail("render.spacing", "must be positive");
        }
        if (rd.contains("framebuffer")) {
            const std::string name = r.string(rd["framebuffer"], "render.framebuffer");
            auto f = parse_framebuffer(name);
            if (!f && name != "auto") throw r.fail("render.framebuffer", "must be auto, rgba8, rgba16f or rgba32f");
            s.render.framebuffer = f;
        }
        if (rd.contains("threads")) s.render.threads = r.positive_int(rd["threads"], "render.threads", 1024);
        if (rd.contains("budget")) {
            const json& b = rd["budget"];
            s.render.budget = b.is_string() ? parse_size(b.get<std::string>(), source + ": render.budget")
                                            : r.whole(b, "render.budget", 1, 1e18);
        }
        if (rd.contains("device")) s.render.device = r.string(rd["device"], "render.device");
        if (rd.contains("shading")) s.render.shading = r.shading(rd["shading"], "render.shading");
        if (rd.contains("preintegrated")) s.render.preintegrated = r.boolean(rd["preintegrated"], "render.preintegrated");
        if (rd.contains("cap_clip_planes"))
            s.render.cap_clip_planes = r.boolean(rd["cap_clip_planes"], "render.cap_clip_planes");
        if (rd.contains("blend")) {
            auto b = parse_blend(r.string(rd["blend"], "render.blend"));
            if (!b) throw r.fail("render.blend", "must be \"composite\", \"mip\", \"minip\" or \"average\"");
            s.render.blend = *b;
        }
        if (rd.contains("order")) {
            const std::string o = r.string(rd["order"], "render.order");
            if (o != "front-to-back" && o != "back-to-front")
                throw r.fail("render.order", "must be \"front-to-back\" or \"back-to-front\"");
            s.render.compositing.front_to_back = o == "front-to-back";
        }
        if (rd.contains("termination")) {
            s.render.compositing.eps = r.number(rd["termination"], "render.termination");
            if (!(s.render.compositing.eps >= 0 && s.render.compositing.eps < 1))
                throw r.fail("render.termination", "must be in [0, 1) (the opacity short of 1 at which a ray stops)");
        }
        if (rd.contains("occupancy_cell")) {
            const json& oc = rd["occupancy_cell"];
            s.render.occupancy_cell = oc.is_number_integer() && oc.get<int64_t>() == 0
                                          ? 0u
                                          : uint32_t(r.positive_int(oc, "render.occupancy_cell", 1024));
            if (s.render.occupancy_cell % 4 != 0)
                throw r.fail("render.occupancy_cell", "must be 0 (off) or a multiple of 4 voxels");
        }
        if (rd.contains("steps_per_slice"))
            s.render.steps_per_slice = r.positive_int(rd["steps_per_slice"], "render.steps_per_slice", kMaxStepsPerSlice);
        if (rd.contains("termination_every"))
            s.render.compositing.every = r.positive_int(rd["termination_every"], "render.termination_every", 100000);
        if (rd.contains("section")) {
            const json& sj = rd["section"];
            if (sj.is_string()) {
                s.render.section = parse_section(sj.get<std::string>(), source + ": render.section");
            } else if (sj.is_array()) {
                SectionSpec sec;
                sec.plane = unit_clip_plane(r.plane(sj, "render.section"), source + ": render.section");
                s.render.section = sec;
            } else {
                throw r.fail("render.section", "must be \"sagittal\", \"coronal\", \"axial\" or [nx, ny, nz, d]");
            }
            if (rd.contains("section_offset")) s.render.section->offset = r.number(rd["section_offset"], "render.section_offset");
            aim_at_section(*s.render.section, s.camera);
        }
        if (rd.contains("clip_planes")) {
            const json& cp = rd["clip_planes"];
            if (!cp.is_array() || cp.size() > kMaxClipPlanes)
                throw r.fail("render.clip_planes", "must be a list of at most 6 planes [nx, ny, nz, d]");
            for (const json& p : cp)
                s.render.clip_planes.push_back(unit_clip_plane(r.plane(p, "render.clip_planes"), source + ": render.clip_planes"));
        }
        if (rd.contains("window")) {
            const json& w = rd["window"];
            if (!w.is_array() || w.size() != 2) throw r.fail("render.window", "must be [centre, width]");
            WindowLevel wl{r.number(w[0], "render.window"), r.number(w[1], "render.window")};
            if (!(wl.width > 0)) throw r.fail("render.window", "width must be positive");
            s.render.window_level = wl;
        }
    }
    return s;
}

Scene load_scene_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw file_error(path, "cannot open scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_scene(ss.str(), path, fs::path(path).parent_path().string());
}

Scene default_scene() {
    Scene s = load_scene_file(asset_path("scenes/default.json"));
    s.source = "<built-in default scene>";
    return s;
}

std::string default_tf_for(const Volume& v) {
    const VoxelType t = v.type();
    if (t != VoxelType::I16 && t != VoxelType::U16) return "grayscale";
    const double lowest = t == VoxelType::I16 ? -32768.0 : 0.0, highest = t == VoxelType::I16 ? 32767.0 : 65535.0;
    const bool reaches_below_zero = std::min(v.rescale.apply(lowest), v.rescale.apply(highest)) < 0;
    return reaches_below_zero ? "ct-bone" : "grayscale";
}

Encoding resolve_encoding(const VolumeSpec& v, const RenderSpec& r) {
    if (v.encoding) return *v.encoding;
    return r.shading.enabled ? Encoding::Bc3Gradient : Encoding::Bc4;
}

uint64_t parse_size(const std::string& text, const std::string& option) {
    std::size_t pos = 0;
    double v = 0;
    try {
        v = std::stod(text, &pos);
    } catch (...) {
        throw Error(option + ": '" + text + "' is not a size (e.g. 768MiB, 2GiB, 1000000)");
    }
    std::string unit = text.substr(pos);
    double mult = 1;
    if (unit.empty() || unit == "B") mult = 1;
    else if (unit == "KiB" || unit == "K") mult = 1024.0;
    else if (unit == "MiB" || unit == "M") mult = 1024.0 * 1024;
    else if (unit == "GiB" || unit == "G") mult = 1024.0 * 1024 * 1024;
    else if (unit == "KB") mult = 1e3;
    else if (unit == "MB") mult = 1e6;
    else if (unit == "GB") mult = 1e9;
    else throw Error(option + ": unknown unit '" + unit + "' (B, KiB, MiB, GiB, KB, MB, GB)");
    if (!(v > 0) || !std::isfinite(v * mult) || v * mult > 1e18)
        throw Error(option + ": size must be positive, got '" + text + "'");
    return uint64_t(v * mult);
}

std::string format_bytes(uint64_t bytes) {
    char buf[64];
    if (bytes >= (uint64_t(1) << 30)) std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1 << 30));
    else if (bytes >= (1u << 20)) std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
    else if (bytes >= 1024) std::snprintf(buf, sizeof buf, "%.1f KiB", double(bytes) / 1024.0);
    else std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
    return buf;
}

}  // namespace voltex

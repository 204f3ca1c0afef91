#include "app/scene_options.h"

#include <cmath>

#include "util/error.h"

namespace voltex {
namespace {

std::array<double, 3> triple(const std::string& option, const std::string& text) {
    auto parts = split_list(text);
    if (parts.size() != 3) throw Error(option + ": expected three numbers X,Y,Z, got '" + text + "'");
    std::array<double, 3> v{};
    for (int i = 0; i < 3; ++i) {
        std::size_t pos = 0;
        try {
            v[i] = std::stod(parts[i], &pos);
        } catch (...) {
            pos = 0;
        }
        if (pos == 0 || pos != parts[i].size() || !std::isfinite(v[i]))
            throw Error(option + ": '" + parts[i] + "' is not a number");
    }
    return v;
}

bool on_off(const std::string& option, const std::string& v) {
    if (v == "on") return true;
    if (v == "off") return false;
    throw Error(option + ": must be on or off, got '" + v + "'");
}

}  // namespace

std::optional<RawOptions> raw_options_from_args(Args& args) {
    auto dims = args.value("--raw-dims");
    auto type = args.value("--raw-type");
    auto endian = args.value("--raw-endian");
    auto spacing = args.value("--raw-spacing");
    auto offset = args.number("--raw-offset");
    if (!dims && !type && !endian && !spacing && !offset) return std::nullopt;
    // --raw-spacing alone is how a TIFF stack gets its voxel size; dims stay 0 then.
    const bool spacing_only = spacing && !dims && !type && !endian && !offset;
    if (!spacing_only && (!dims || !type))
        throw Error("--raw-dims and --raw-type: both are needed to read a raw volume");
    RawOptions o{};
    if (!spacing_only) {
        auto d = triple("--raw-dims", *dims);
        for (int i = 0; i < 3; ++i) {
            if (d[i] != std::floor(d[i])) throw Error("--raw-dims: dims must be whole numbers");
            o.dims[i] = int64_t(d[i]);
        }
        o.type = parse_voxel_type(*type);
    }
    if (endian) {
        if (*endian != "little" && *endian != "big") throw Error("--raw-endian: must be little or big");
        o.big_endian = *endian == "big";
    }
    if (spacing) {
        o.spacing = triple("--raw-spacing", *spacing);
        for (double s : o.spacing)
            if (s <= 0) throw Error("--raw-spacing: spacings must be positive");
    }
    if (offset) {
        if (*offset < 0 || *offset != std::floor(*offset)) throw Error("--raw-offset: must be a whole number >= 0");
        o.offset = uint64_t(*offset);
    }
    return o;
}

Scene scene_from_args(Args& args) {
    auto positional = args.positionals();
    if (positional.size() > 1) throw Error(positional[1] + ": only one scene file may be given");
    auto volumes = args.values("--volume");
    Scene scene;
    if (!positional.empty()) {
        scene = load_scene_file(positional[0]);
    } else if (volumes.empty()) {
        scene = default_scene();
    } else {
        scene.source = "command line";
    }
    auto raw = raw_options_from_args(args);
    auto series = args.value("--series");
    for (const auto& path : volumes) {
        VolumeSpec v;
        v.path = path;
        if (series) v.series = *series;
        v.raw = raw;
        scene.volumes.push_back(v);
    }
    if (series && volumes.empty()) {
        for (auto& v : scene.volumes) v.series = *series;  // overrides the scene's choice
    }
    auto brick_size = args.count("--brick-size", 4, 16384);
    if (brick_size && *brick_size % 4 != 0) throw Error("--brick-size: must be a multiple of 4");
    auto division = args.value("--division");
    std::array<uint32_t, 3> parts{1, 1, 1};
    if (division) {
        auto d = triple("--division", *division);
        for (int a = 0; a < 3; ++a) {
            if (d[a] < 1 || d[a] != std::floor(d[a])) throw Error("--division: parts must be whole numbers >= 1");
            parts[a] = uint32_t(d[a]);
        }
    }
    auto tf = args.value("--tf");
    std::optional<CropBox> crop;
    if (auto c = args.value("--crop")) crop = parse_crop(*c, "--crop");
    auto enc = args.value("--encoding");
    auto quality = args.value("--quality");
    for (auto& v : scene.volumes) {
        if (tf) v.tf = *tf;
        if (crop) v.crop = crop;
        if (brick_size) v.bricking.image_size = {*brick_size, *brick_size, *brick_size};
        if (division) v.bricking.division = parts;
        if (enc) {
            auto e = parse_encoding(*enc);
            if (!e && *enc != "auto") throw Error("--encoding: must be auto, " + encoding_names() + ", got '" + *enc + "'");
            v.encoding = e;
        }
        if (quality) {
            auto q = parse_quality(*quality);
            if (!q) throw Error("--quality: must be fast, balanced or best, got '" + *quality + "'");
            v.quality = *q;
        }
    }
    if (auto p = args.value("--placement")) {
        auto pl = parse_placement(*p);
        if (!pl) throw Error("--placement: must be auto, centre or file, got '" + *p + "'");
        scene.placement = *pl;
    }
    RenderSpec& r = scene.render;
    // A named section aims the camera at it; --azimuth and --elevation below may still turn it.
    if (auto sec = args.value("--section")) {
        r.section = parse_section(*sec, "--section");
        aim_at_section(*r.section, scene.camera);
    }
    if (auto off = args.number("--section-offset")) {
        if (!r.section) throw Error("--section-offset: only with --section");
        r.section->offset = *off;
    }
    if (auto t = args.count("--threads", 1, 1024)) r.threads = *t;
    if (auto w = args.count("--width", 1, 16384)) r.width = *w;
    if (auto h = args.count("--height", 1, 16384)) r.height = *h;
    if (auto a = args.number("--azimuth")) scene.camera.azimuth_deg = *a;
    if (auto e = args.number("--elevation")) scene.camera.elevation_deg = *e;
    if (auto z = args.number("--zoom")) {
        if (*z <= 0) throw Error("--zoom: must be positive");
        scene.camera.zoom = *z;
    }
    if (auto f = args.number("--fov")) scene.camera.fov_deg = *f;
    if (args.flag("--orthographic")) scene.camera.orthographic = true;
    if (auto s = args.number("--spacing")) {
        if (*s <= 0) throw Error("--spacing: must be positive");
        r.spacing = *s;
    }
    if (auto fb = args.value("--framebuffer")) {
        auto f = parse_framebuffer(*fb);
        if (!f && *fb != "auto") throw Error("--framebuffer: must be auto, rgba8, rgba16f or rgba32f, got '" + *fb + "'");
        r.framebuffer = f;
    }
    if (auto bg = args.value("--background")) {
        auto c = triple("--background", *bg);
        r.background = glm::vec3(float(c[0]), float(c[1]), float(c[2]));
    }
    if (auto sh = args.value("--shading")) r.shading.enabled = on_off("--shading", *sh);
    if (auto p = args.value("--preintegrated")) r.preintegrated = on_off("--preintegrated", *p);
    if (auto b = args.value("--blend")) {
        auto m = parse_blend(*b);
        if (!m) throw Error("--blend: must be composite, mip, minip or average, got '" + *b + "'");
        r.blend = *m;
    }
    if (auto o = args.value("--order")) {
        if (*o != "front-to-back" && *o != "back-to-front")
            throw Error("--order: must be front-to-back or back-to-front, got '" + *o + "'");
        r.compositing.front_to_back = *o == "front-to-back";
    }
    if (auto e = args.number("--termination")) {
        if (!(*e >= 0 && *e < 1)) throw Error("--termination: must be in [0, 1) (0: rays never stop early)");
        r.compositing.eps = *e;
    }
    if (auto n = args.count("--termination-every", 1, 100000)) r.compositing.every = *n;
    if (auto n = args.count("--steps-per-slice", 1, kMaxStepsPerSlice)) r.steps_per_slice = *n;
    if (auto c = args.count("--occupancy-cell", 0, 1024)) {
        if (*c % 4 != 0) throw Error("--occupancy-cell: must be 0 (off) or a multiple of 4 voxels");
        r.occupancy_cell = *c;
    }
    if (auto w = args.value("--window")) {
        auto cw = split_list(*w);
        double c = 0, width = 0;
        std::size_t p0 = 0, p1 = 0;
        try {
            if (cw.size() == 2) c = std::stod(cw[0], &p0), width = std::stod(cw[1], &p1);
        } catch (...) {
            p0 = 0;
        }
        if (cw.size() != 2 || p0 != cw[0].size() || p1 != cw[1].size() || !(width > 0) || !std::isfinite(c))
            throw Error("--window: expected CENTRE,WIDTH in data units with WIDTH > 0, got '" + *w + "'");
        r.window_level = WindowLevel{c, width};
    }
    const auto planes = args.values("--clip-plane");
    if (!planes.empty()) {
        if (planes.size() > kMaxClipPlanes) throw Error("--clip-plane: at most 6 clip planes");
        r.clip_planes.clear();  // the command line's planes replace the scene's
        for (const auto& p : planes) r.clip_planes.push_back(parse_clip_plane(p, "--clip-plane"));
    }
    if (auto c = args.value("--caps")) r.cap_clip_planes = on_off("--caps", *c);
    if (auto b = args.value("--budget")) r.budget = parse_size(*b, "--budget");
    if (auto d = args.value("--device")) r.device = *d;
    if (auto c = args.value("--cache")) r.cache_dir = *c;
    return scene;
}

std::string shared_options_help() {
    return R"(Shared options (override the scene file):
  --volume PATH           add a volume (.nii .nii.gz .nrrd .nhdr .raw .raw.gz, a DICOM series
                          or TIFF stack: folder or one file of it); repeatable
  --series UID|N          DICOM folder with several series: which one (UID or 1-based index)
  --raw-dims X,Y,Z --raw-type u8|i16|u16|f32 --raw-endian little|big
  --raw-spacing X,Y,Z --raw-offset N        how to read raw files (--raw-spacing alone:
                          voxel size of a TIFF stack)
  --tf NAME|FILE          a preset (ct-bone, ct-soft-tissue, ct-angio, ct-lung, mri-brain,
                          mr-default, mr-angio, grayscale) or a JSON file
  --encoding E            texture encoding: auto (default: bc4, or bc3-gradient with shading),
                          rgba8 and bc3 (classified on the CPU), r8, r16, bc4, bc3-gradient
                          (scalars, TF in the shader)
  --quality fast|balanced|best               block encoder quality (default balanced)
  --shading on|off        Blinn-Phong headlight shading of scalar encodings (default off)
  --preintegrated on|off  pre-integrated classification of scalar encodings (default on)
  --blend composite|mip|minip|average        how samples along a ray combine (default composite)
  --order front-to-back|back-to-front   composite order (default front-to-back: under
                          blending, rays stop once opaque; back-to-front: over, every slice)
  --termination EPS       front to back: a ray stops at opacity 1 - EPS (default 1/256; 0: never)
  --termination-every N   steps between updates of the termination mask (default 32)
  --steps-per-slice N     composite: steps of the spacing that each slice samples and
                          composites in its shader (1 to 16; default by the spacing:
                          8 below 0.75, 6 up to 3, 4 beyond)
  --occupancy-cell N      empty-space skipping: slice only cells of N^3 voxels the TF shows
                          (default 16, a multiple of 4; 0: whole bricks)
  --window C,W            MIP/MinIP/average, sections and caps: grayscale window centre
                          and width (data units) instead of the TF's colour
  --placement auto|centre|file   where volumes sit: centre (each at its translate, the
                          file's orientation unused), file (where the header puts it: NIfTI
                          sform/qform, NRRD space directions, DICOM orientation; LPS mm), auto
                          (default: file for several volumes that all carry a world frame)
  --crop X0:X1,Y0:Y1,Z0:Z1   keep these voxel ranges of every volume (end excluded; ':' keeps
                          an axis); the box stays where it lay in the volume
  --clip-plane NX,NY,NZ,D keep world points with n.p + d >= 0; repeatable, at most 6 (with
                          centred placement the first volume's centre is the origin)
  --caps on|off           each clip plane shows the section where it cuts a scalar volume,
                          opaque, in front of what it keeps (default off; viewer: K)
  --section sagittal|coronal|axial|NX,NY,NZ,D   a section view: the scalars on one plane
                          (scalar encodings), opaque, through the TF or --window; named ones
                          go through the scene's centre, seen straight on (orthographic)
  --section-offset MM     move a named section along its axis
  --threads N             worker threads (default: hardware concurrency)
  --width W --height H    image size (default 512x512)
  --azimuth D --elevation D --zoom F --fov D --orthographic    camera
  --spacing S             slice spacing in voxels of the finest volume (default 0.5)
  --framebuffer auto|rgba8|rgba16f|rgba32f   render-target precision (default auto: rgba16f
                          where the device's half-float blending rounds to nearest and the
                          slices are few enough, rgba32f otherwise)
  --background R,G,B      background colour in [0, 1]
  --brick-size N          split volumes into bricks of N^3 voxel images (multiple of 4)
  --division X,Y,Z        split volumes into X*Y*Z bricks (a division pattern)
  --budget SIZE           device-memory budget (768MiB, 2GiB, bytes)
  --device N|TEXT         Vulkan device index or name substring
  --cache DIR             keep encoded textures in DIR (KTX2) and reuse them
  --stats FILE.json       write timings, memory and counts of this run
)";
}

ContextOptions context_options(Args& args, const Scene& scene) {
    ContextOptions co;
    co.validation = args.flag("--validation");
    co.device = scene.render.device;
    return co;
}

}  // namespace voltex

// Numerical stability at the extremes (issue 6, item 3): slice counts from 1 to 10,000,
// per-sample opacities near 0 and at 1, opacity correction at extreme spacings, degenerate
// and oversized volumes, voxel values at the limits of their type, NaN/Inf, extreme views
// and extreme transfer functions.
//
// Every test asserts against an analytic value or the CPU reference renderer with a bound
// stated next to it, together with the error measured on lavapipe (Mesa 22.3, llvmpipe).
// Errors are on the 0..1 scale unless written "/255". Validation is on; any validation
// message fails the test. Images are small (16x16 to 64x64) so the file runs in seconds.
//
// Precision facts the bounds rely on:
//  - RGBA32F target: float blending, error ~1e-7 per blend; the opacity correction
//    a' = 1 - (1 - a)^(step/D0) is computed with float pow in the shader.
//  - RGBA16F target: half floats (11-bit significand). lavapipe rounds every blend result
//    toward zero when it stores it (a simulation of that gives -3.5/255 at 128 slices of
//    a = 0.05, Render.OpacityCorrectionMatchesAnalyticAtEverySpacing measures -3.2/255, and
//    it predicts the -4.82/255 measured below exactly), and any contribution below half an
//    ulp of the running sum is lost even with round-to-nearest, so per-sample opacities
//    ~1e-4 stall once the sum passes ~0.1-0.25.
//  - RGBA8 target: any per-slice contribution below 0.5/255 is lost (docs/architecture.md, section 6).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "classify/classify.h"
#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "render/reference_renderer.h"
#include "render/slice_geometry.h"
#include "render/blend_probe.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "test_support.h"
#include "util/error.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "volume/nrrd_writer.h"
#include "volume/phantoms.h"
#include "volume/read_volume.h"

using namespace voltex;
using namespace voltex::test;

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::string write_tf(const std::string& name, const std::string& json) {
    std::string path = output_dir() + "/stability_" + name + ".json";
    std::ofstream(path) << json;
    return path;
}

// One colour and one opacity for every value.
std::string constant_tf(const std::string& name, double r, double g, double b, double a) {
    const std::string c = num(r) + ", " + num(g) + ", " + num(b);
    return write_tf(name, R"({"space": "normalized", "color": [[0, )" + c + "], [1, " + c +
                              R"(]], "opacity": [[0, )" + num(a) + "], [1, " + num(a) + "]]}");
}

PreparedScene scene_of(Volume vol, const VolumeSpec& spec, const CameraParams& cam, const RenderSpec& r,
                       WorkerPool& pool, uint32_t max_image_dim = 4096) {
    PreparedScene s;
    s.scene.camera = cam;
    s.scene.render = r;
    s.scene.source = "stability test scene";
    s.scene.volumes = {spec};
    // These cases were written for the pre-classified path: BC3 unless a test says otherwise.
    VolumeSpec v = spec;
    if (!v.encoding) v.encoding = Encoding::Bc3;
    s.volumes.push_back(prepare_volume(v, std::move(vol), r, pool, {max_image_dim, true}));
    update_bounds(s);
    return s;
}

// Orthographic zoom that shows `half_extent` world units either side of the centre vertically.
void fit_ortho(PreparedScene& s, double half_extent) { s.scene.camera.zoom = s.radius / half_extent; }

struct GpuFrame {
    uint32_t width = 0, height = 0;
    std::vector<float> rgba;  // the target as stored (read_back_float)
    FrameInfo frame;
    Camera camera;

    glm::dvec4 at(uint32_t x, uint32_t y) const {
        const float* p = &rgba[4 * (std::size_t(y) * width + x)];
        return {p[0], p[1], p[2], p[3]};
    }
    std::vector<float> rgb() const {
        std::vector<float> out;
        out.reserve(std::size_t(width) * height * 3);
        for (std::size_t i = 0; i < rgba.size(); i += 4) out.insert(out.end(), &rgba[i], &rgba[i + 3]);
        return out;
    }
    bool all_finite() const {
        return std::all_of(rgba.begin(), rgba.end(), [](float v) { return std::isfinite(v); });
    }
};

struct GpuOptions {
    double anchor_shift = 0;         // move the plane anchor this many steps along the view
    std::optional<double> exponent;  // step / D0 for the opacity correction (default: spacing)
};

// Upload, render and read back as render_headless does, but keep the float target, and
// optionally anchor the planes elsewhere (a box centred on the anchor always gets an even
// number of planes) or pass another opacity reference length.
GpuFrame render_gpu(VulkanContext& ctx, const PreparedScene& s, const GpuOptions& o = {}) {
    const RenderSpec& r = s.scene.render;
    GpuFrame f;
    f.width = r.width;
    f.height = r.height;
    f.camera = scene_camera(s);
    GpuScene gpu = upload_scene(ctx, s);
    Renderer renderer(ctx, {r.width, r.height, target_format(ctx, s).format, r.background});
    renderer.set_modes(render_modes(r));
    renderer.set_scene(draw_volumes(s, gpu), draw_boxes(s, gpu));
    const double step = r.spacing * s.delta0;
    const double delta0 = o.exponent ? step / *o.exponent : s.delta0;
    const glm::dvec3 anchor = s.centre + f.camera.forward * (o.anchor_shift * step);
    f.frame = renderer.render(f.camera, anchor, step, delta0);
    f.rgba = renderer.read_back_float();
    return f;
}

// The reference samples what the GPU samples: each drawn brick's decoded texture.
ReferenceImage reference_of(const PreparedScene& s, const Camera& cam, double step_voxels, WorkerPool& pool) {
    std::size_t n = 0;
    for (const auto& v : s.volumes) n += v.textures.bricks.size();
    std::vector<RgbaVolume> decoded;
    decoded.reserve(n);  // boxes point into it
    std::vector<ReferenceVolume> boxes;
    for (const auto& v : s.volumes)
        for (const auto& b : v.textures.bricks) {
            decoded.push_back(decode_texture(b.texture, pool));
            ReferenceVolume rv;
            rv.rgba = &decoded.back();
            rv.straight = b.texture.encoding == Encoding::Bc3;  // bc3 holds straight colour
            rv.box = b.box;
            boxes.push_back(rv);
        }
    ReferenceSettings rs;
    rs.step = step_voxels * s.delta0;
    rs.delta0 = s.delta0;
    rs.background = glm::dvec3(s.scene.render.background);
    return render_reference(boxes, cam, rs, pool);
}

std::vector<float> to_float(const ReferenceImage& r) { return {r.rgb.begin(), r.rgb.end()}; }

void save_pair(const std::string& name, const GpuFrame& gpu, const ReferenceImage* ref) {
    write_png_rgba8(output_dir() + "/stability_" + name + "_gpu.png", rgba8_from_rgb(gpu.rgb(), gpu.width, gpu.height));
    if (ref)
        write_png_rgba8(output_dir() + "/stability_" + name + "_reference.png",
                        rgba8_from_rgb(to_float(*ref), ref->width, ref->height));
}

// Where the ray of pixel (px, py) enters the box shrunk by `margin` (unit coordinates, a
// negative margin grows it), in the box's unit coordinates; nullopt if it misses.
std::optional<glm::dvec3> entry_unit(const Camera& cam, uint32_t px, uint32_t py, const SliceBox& box,
                                     double margin) {
    Ray ray = pixel_ray(cam, px, py);
    glm::dmat4 inv = glm::inverse(box.unit_to_world);
    glm::dvec3 o(inv * glm::dvec4(ray.origin, 1.0)), d(inv * glm::dvec4(ray.dir, 0.0));
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
            if (o[a] < margin || o[a] > 1 - margin) return std::nullopt;
            continue;
        }
        double ta = (margin - o[a]) / d[a], tb = (1 - margin - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (!(t1 > t0)) return std::nullopt;
    return o + std::max(t0, 0.0) * d;
}

// Length (world units) of the ray of pixel (px, py) inside the box.
double path_length(const Camera& cam, uint32_t px, uint32_t py, const SliceBox& box) {
    Ray ray = pixel_ray(cam, px, py);
    glm::dmat4 inv = glm::inverse(box.unit_to_world);
    glm::dvec3 o(inv * glm::dvec4(ray.origin, 1.0)), d(inv * glm::dvec4(ray.dir, 0.0));
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();  // from the near plane on
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
            if (o[a] < 0 || o[a] > 1) return 0;
            continue;
        }
        double ta = -o[a] / d[a], tb = (1 - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return std::max(t1 - t0, 0.0);
}

// Largest difference (0..255 scale) between two RGB float images over the pixels whose ray
// runs at least `min_path` world units through `box`: silhouette pixels, where the ray only
// grazes the box, are left out (there the planes and the reference's samples see different
// amounts of the box, an aliasing of slicing, not an error of the renderer).
double max_abs_where_path(const std::vector<float>& a, const std::vector<float>& b, const Camera& cam,
                          const SliceBox& box, double min_path, int* count = nullptr) {
    double worst = 0;
    int n = 0;
    for (uint32_t y = 0; y < cam.height; ++y)
        for (uint32_t x = 0; x < cam.width; ++x) {
            if (path_length(cam, x, y, box) < min_path) continue;
            ++n;
            for (int c = 0; c < 3; ++c) {
                std::size_t i = 3 * (std::size_t(y) * cam.width + x) + std::size_t(c);
                worst = std::max(worst, 255.0 * std::abs(double(a[i]) - double(b[i])));
            }
        }
    if (count) *count = n;
    return worst;
}

// Largest |gpu - expected| over R, G, B of the pixels `select` picks; counts them in `count`.
double max_error(const GpuFrame& f, const std::function<bool(uint32_t, uint32_t)>& select,
                 const std::function<glm::dvec3(uint32_t, uint32_t)>& expected, int* count = nullptr) {
    double worst = 0;
    int n = 0;
    for (uint32_t y = 0; y < f.height; ++y)
        for (uint32_t x = 0; x < f.width; ++x) {
            if (!select(x, y)) continue;
            ++n;
            glm::dvec4 g = f.at(x, y);
            glm::dvec3 e = expected(x, y);
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(g[c] - e[c]));
        }
    if (count) *count = n;
    return worst;
}

// The image of a constant medium of stored texel `t` (premultiplied bytes) over `depth`
// voxels, composited over `bg`: colour = rgb/a * (1 - (1 - a)^depth) + bg * (1 - a)^depth.
glm::dvec3 constant_medium(const uint8_t* t, double depth, glm::dvec3 bg) {
    const double a = t[3] / 255.0, transmittance = std::pow(1 - a, depth);
    glm::dvec3 rgb(t[0] / 255.0, t[1] / 255.0, t[2] / 255.0);
    return rgb / a * (1 - transmittance) + bg * transmittance;
}

CameraParams axis_ortho() {
    CameraParams c;
    c.azimuth_deg = 0;  // looks along +y
    c.elevation_deg = 0;
    c.orthographic = true;
    return c;
}

Volume two_halves(VoxelType type, float lo, float hi, uint32_t n = 8) {
    std::vector<float> values(static_cast<std::size_t>(n) * n * n);
    for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
            for (uint32_t x = 0; x < n; ++x) values[(std::size_t(z) * n + y) * n + x] = x < n / 2 ? lo : hi;
    Volume v = volume_of({n, n, n}, type, values);
    v.source = std::string("two-halves-") + voxel_type_name(type);
    return v;
}

}  // namespace

// ---- slice counts --------------------------------------------------------------------------

// A spacing of 6 voxels through an 8^3 constant cube (planes anchored so that one passes
// through the centre): slices stand for slabs cut to the box, so the centre plane's slab is 6
// voxels and the two planes whose slabs reach in hold the last voxel at each end. The image
// is the whole depth, a' = 1 - (1 - a)^8, composited over the background, not the one
// sample's 1 - (1 - a)^6 of plain slicing; pixels off the box are the background. Bounds:
// RGBA32F 1e-5 (float pow and three blends; measured 1.1e-7); RGBA16F 2e-3 (three
// half-float stores rounded toward zero: < 1 ulp = 4.9e-4 each in [0.5, 1); measured
// 5.3e-4 inside, 2.0e-4 on the background).
TEST(Stability, CoarseSlicesCompositeTheWholeDepth) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = constant_tf("one_slice", 1.0, 0.6, 0.2, 0.2);
    spec.encoding = Encoding::Rgba8;
    for (auto [fb, bound] : {std::pair{FramebufferFormat::Rgba32f, 1e-5}, std::pair{FramebufferFormat::Rgba16f, 2e-3}}) {
        RenderSpec r;
        r.width = r.height = 32;
        r.spacing = 6;
        r.steps_per_slice = 1;  // one sample a plane: the blend unit's composite
        r.framebuffer = fb;
        r.background = {0.1f, 0.3f, 0.5f};
        PreparedScene s = scene_of(make_constant_cube({8, 8, 8}, 1.0f), spec, axis_ortho(), r, pool);
        GpuFrame f = render_gpu(*ctx, s, {0.5, std::nullopt});
        EXPECT_EQ(f.frame.planes, 3u);
        ASSERT_TRUE(f.all_finite());
        const uint8_t* t = s.volumes[0].textures.rgba.texel(0, 0, 0);
        const glm::dvec3 bg(r.background);
        const SliceBox& box = s.volumes[0].box;
        int inside = 0, outside = 0;
        double err_in = max_error(
            f, [&](uint32_t x, uint32_t y) { return entry_unit(f.camera, x, y, box, 0.02).has_value(); },
            [&](uint32_t, uint32_t) { return constant_medium(t, 8.0, bg); }, &inside);
        double err_out = max_error(
            f, [&](uint32_t x, uint32_t y) { return !entry_unit(f.camera, x, y, box, -0.02).has_value(); },
            [&](uint32_t, uint32_t) { return bg; }, &outside);
        std::cout << framebuffer_name(fb) << " spacing 6: max error " << err_in << " inside (" << inside
                  << " px), " << err_out << " outside (" << outside << " px)\n";
        EXPECT_GT(inside, 100);
        EXPECT_GT(outside, 100);
        EXPECT_LE(err_in, bound) << framebuffer_name(fb);
        EXPECT_LE(err_out, bound) << framebuffer_name(fb);
    }
    expect_no_validation_messages(*ctx);
}

// 10,000 planes: a box 100 voxels deep at spacing 0.01, seen along its long axis with an
// orthographic camera, TF alpha 3/255 (per sample a' = 1.18e-4). Analytic: 1 - (1 - a)^100.
// Bound for RGBA32F: 0.25/255 (10,000 float blends and float pow; measured 0.03/255).
// RGBA16F cannot hold this sum (design limitation of half floats, not a lavapipe bug): each
// contribution of 1.18e-4 falls below half an ulp once the sum passes 0.125-0.25, so the
// result stalls far below 0.69 (simulated: 0.125 rounding toward zero, 0.25 rounding to
// nearest; measured 0.125). Asserted here so that the limitation stays documented: scenes
// with 10^4 slices of tiny opacity need --framebuffer rgba32f.
// And a spacing that would need more than kMaxSlicePlanes planes fails with a message.
TEST(Stability, TenThousandSlicesMatchAnalytic) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = constant_tf("ten_thousand", 1, 1, 1, 3.0 / 255);
    spec.encoding = Encoding::Rgba8;
    double err32 = 0, err16 = 0;
    for (FramebufferFormat fb : {FramebufferFormat::Rgba32f, FramebufferFormat::Rgba16f}) {
        RenderSpec r;
        r.width = r.height = 16;
        r.spacing = 0.01;
        r.steps_per_slice = 1;  // 10,000 blends, not 10,000 / 8
        r.framebuffer = fb;
        PreparedScene s = scene_of(make_constant_cube({8, 100, 8}, 1.0f), spec, axis_ortho(), r, pool);
        fit_ortho(s, 5.5);
        GpuFrame f = render_gpu(*ctx, s);
        // 10,000 slabs, the last two planes' cut at the box's far face.
        EXPECT_NEAR(f.frame.planes, 10000u, 1);
        // One box: all planes in one draw between two refreshes of the termination mask.
        EXPECT_EQ(f.frame.draw_calls, f.frame.mask_refreshes + 1);
        ASSERT_TRUE(f.all_finite());
        const uint8_t* t = s.volumes[0].textures.rgba.texel(0, 0, 0);
        ASSERT_EQ(t[3], 3);
        int inside = 0;
        double err = max_error(
            f, [&](uint32_t x, uint32_t y) { return entry_unit(f.camera, x, y, s.volumes[0].box, 0.1).has_value(); },
            [&](uint32_t, uint32_t) { return constant_medium(t, 100.0, glm::dvec3(0.0)); }, &inside);
        EXPECT_GT(inside, 20);
        (fb == FramebufferFormat::Rgba32f ? err32 : err16) = err;
        std::cout << framebuffer_name(fb) << " 10,000 slices: expected " << constant_medium(t, 100.0, glm::dvec3(0.0)).x
                  << ", centre " << f.at(8, 8).x << ", max error " << err * 255 << "/255\n";
        if (fb == FramebufferFormat::Rgba32f) {
            // The plane cap: 100 voxels at 1e-4 would be 10^6 planes.
            Camera cam = scene_camera(s);
            try {
                build_slice_geometry({s.volumes[0].box}, cam, s.centre, 1e-4 * s.delta0);
                ADD_FAILURE() << "no error for 10^6 planes";
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find("--spacing"), std::string::npos) << e.what();
                EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxSlicePlanes)), std::string::npos) << e.what();
            }
        }
    }
    EXPECT_LE(err32, 0.25 / 255);
    // Half floats cannot hold the sum whatever the driver's rounding (with rounding to nearest
    // it stalls at 0.25, 112/255 short), so the default must not pick them for 10^4 slices.
    EXPECT_GT(err16, 50.0 / 255) << "RGBA16F now holds 10^4 contributions of 1e-4: update the comment and docs";
    EXPECT_EQ(choose_framebuffer(*ctx, 10000).format, FramebufferFormat::Rgba32f);
    expect_no_validation_messages(*ctx);
}

// ---- opacity near 0 and at 1 ---------------------------------------------------------------

// Per-sample opacity ~1e-4: TF alpha 1/255 (the smallest an RGBA8 texel stores) at spacing
// 0.025 gives a' = 9.8e-5 per sample, 1,280 samples through 32 voxels; analytic
// 1 - (254/255)^32 = 0.118 (30/255).
//  - RGBA8 drifts: 9.8e-5 is 0.025 of an 8-bit step, so every blend rounds back to the
//    background: asserted to stay at 0 exactly (error 30/255, asserted > 10/255).
//  - RGBA16F: bound 6/255; measured -4.8/255 (lavapipe rounds each store toward zero, a
//    simulation of that gives -4.8/255; round-to-nearest would give -4.0/255).
//  - RGBA32F: bound 0.25/255; measured 0.02/255.
TEST(Stability, NearZeroOpacityDriftsInRgba8ButNotInFloatTargets) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = constant_tf("near_zero", 1, 1, 1, 1.0 / 255);
    spec.encoding = Encoding::Rgba8;
    const double per_sample = 1 - std::pow(1 - 1.0 / 255, 0.025);
    ASSERT_LT(per_sample, 0.5 / 255);  // below what an 8-bit target can add
    ASSERT_NEAR(per_sample, 1e-4, 0.05e-4);
    for (auto [fb, bound] : {std::pair{FramebufferFormat::Rgba8, 0.0}, std::pair{FramebufferFormat::Rgba16f, 6.0},
                             std::pair{FramebufferFormat::Rgba32f, 0.25}}) {
        RenderSpec r;
        r.width = r.height = 16;
        r.spacing = 0.025;
        r.steps_per_slice = 1;  // each sample its own blend: what drifts in RGBA8
        r.framebuffer = fb;
        PreparedScene s = scene_of(make_constant_cube({8, 32, 8}, 1.0f), spec, axis_ortho(), r, pool);
        fit_ortho(s, 5.5);
        GpuFrame f = render_gpu(*ctx, s);
        EXPECT_NEAR(f.frame.planes, 1280u, 1);
        ASSERT_TRUE(f.all_finite());
        const uint8_t* t = s.volumes[0].textures.rgba.texel(0, 0, 0);
        ASSERT_EQ(t[3], 1);
        const double expected = constant_medium(t, 32.0, glm::dvec3(0.0)).x;
        auto inside = [&](uint32_t x, uint32_t y) { return entry_unit(f.camera, x, y, s.volumes[0].box, 0.1).has_value(); };
        int n = 0;
        double err = max_error(f, inside, [&](uint32_t, uint32_t) { return glm::dvec3(expected); }, &n);
        EXPECT_GT(n, 20);
        std::cout << framebuffer_name(fb) << " per-sample " << per_sample << " x 1280: expected " << expected * 255
                  << "/255, centre " << f.at(8, 8).x * 255 << "/255, max error " << err * 255 << "/255\n";
        if (fb == FramebufferFormat::Rgba8) {
            EXPECT_GT(err, 10.0 / 255) << "RGBA8 was expected to drift";
            double brightest = max_error(f, inside, [](uint32_t, uint32_t) { return glm::dvec3(0.0); });
            EXPECT_EQ(brightest, 0.0) << "RGBA8 stays at the background";
        } else {
            EXPECT_LE(err, bound / 255) << framebuffer_name(fb);
        }
    }
    expect_no_validation_messages(*ctx);
}

// All-opaque TF (alpha 1 everywhere): the first sample wins, at any spacing. An 8^3 u8 volume
// whose two front layers (facing the camera) hold 200 and the rest 50, colours from a
// data-space TF. Seen along the axis, every plane before the first is hidden: the image is
// the front voxels' texel (bound 1e-6, measured 3e-8: a' = 1 - pow(0, e) = 1 and
// dst * (1 - 1) = 0, so only the float rgb * (a'/a) remains). Oblique and perspective at spacing 0.05 against the reference at 0.01:
// where the ray runs at least 2 spacings through the box, bound max 20/255 (measured
// 10.2/255: the first plane lies up to one spacing behind the entry point, and the colour
// changes by ~3x255 per voxel across the slab's back face); over the whole image PSNR > 28 dB
// (measured 32.5 dB). Silhouette pixels are left out of the max: a ray grazing the box over
// less than a spacing may meet no plane at all, and with an opaque TF one sample is the whole
// colour (measured up to 204/255 there) - the aliasing of slicing, not a renderer error.
TEST(Stability, OpaqueTransferFunctionFirstSampleWins) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = write_tf("opaque", R"({"space": "data",
        "color": [[0, 0, 0.3, 1], [100, 0, 0.3, 1], [150, 1, 0.5, 0], [255, 1, 0.5, 0]],
        "opacity": [[0, 1], [255, 1]]})");
    spec.encoding = Encoding::Rgba8;
    auto volume = [] {
        std::vector<uint8_t> samples(512);
        for (uint32_t z = 0; z < 8; ++z)
            for (uint32_t y = 0; y < 8; ++y)
                for (uint32_t x = 0; x < 8; ++x) samples[(z * 8 + y) * 8 + x] = y < 2 ? 200 : 50;
        Volume v;
        v.dims = {8, 8, 8};
        v.source = "front-slab";
        v.samples = samples;
        return v;
    };
    for (double spacing : {0.25, 0.5, 1.0}) {
        RenderSpec r;
        r.width = r.height = 32;
        r.spacing = spacing;
        r.framebuffer = FramebufferFormat::Rgba32f;
        r.background = {0.2f, 0.7f, 0.2f};
        PreparedScene s = scene_of(volume(), spec, axis_ortho(), r, pool);
        const uint8_t* front = s.volumes[0].textures.rgba.texel(0, 0, 0);
        ASSERT_EQ(front[3], 255);
        ASSERT_EQ(front[0], 255);
        ASSERT_EQ(front[1], 128);
        GpuFrame f = render_gpu(*ctx, s);
        ASSERT_TRUE(f.all_finite());
        int n = 0;
        double err = max_error(
            f, [&](uint32_t x, uint32_t y) { return entry_unit(f.camera, x, y, s.volumes[0].box, 0.02).has_value(); },
            [&](uint32_t, uint32_t) { return glm::dvec3(front[0], front[1], front[2]) / 255.0; }, &n);
        EXPECT_GT(n, 100);
        EXPECT_LE(err, 1e-6) << "spacing " << spacing;
        std::cout << "opaque, spacing " << spacing << ": max error " << err << " over " << n << " px\n";
    }
    CameraParams oblique;
    oblique.azimuth_deg = 30;
    oblique.elevation_deg = 20;
    RenderSpec r;
    r.width = r.height = 48;
    r.spacing = 0.05;
    r.background = {0.2f, 0.7f, 0.2f};
    r.framebuffer = FramebufferFormat::Rgba32f;
    PreparedScene s = scene_of(volume(), spec, oblique, r, pool);
    GpuFrame f = render_gpu(*ctx, s);
    ASSERT_TRUE(f.all_finite());
    ReferenceImage ref = reference_of(s, f.camera, 0.01, pool);
    ImageDiff d = compare_images(f.rgb(), to_float(ref), r.width, r.height);
    save_pair("opaque_oblique", f, &ref);
    int n = 0;
    const double inner = max_abs_where_path(f.rgb(), to_float(ref), f.camera, s.volumes[0].box, 2 * r.spacing, &n);
    std::cout << "opaque oblique vs reference: PSNR " << d.psnr << " dB, max " << d.max_abs << "/255, max "
              << inner << "/255 over the " << n << " px whose ray runs >= 2 spacings through the box\n";
    EXPECT_GT(n, 800);
    EXPECT_LE(inner, 20.0);
    EXPECT_GT(d.psnr, 28.0);
    expect_no_validation_messages(*ctx);
}

// Opacity correction a' = 1 - (1 - a)^(step/D0) at extreme exponents, in the shader itself:
// spacing 6 through an 8^3 cube (the centre plane's slab of 6 voxels and two slabs of one
// voxel at the ends, as above) with the exponent e of a step set from 1e-6 to 1e6 through
// D0; white TF with a = 77/255, black background, so the image is 1 - (1 - a)^(8 e / 6).
// Asserted: finite, non-decreasing in the exponent, > 0 for every exponent, 1 at the top,
// and within 2e-6 + 1e-4 a' of the analytic value (float pow near 1: 1 - pow(x, 1e-6)
// keeps only ~3 significant digits; measured worst 1.6e-7 absolute).
// Then the real thing at spacing 1e-3 (8,000 planes) and 50 (one slab cut to the box): finite
// and equal to 1 - (1 - a)^8, the box's depth, within 1/255 (measured 0.007/255 at 1e-3,
// 1.6e-5/255 at 50).
TEST(Stability, OpacityCorrectionAtExtremeSpacingsIsFiniteAndMonotone) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = constant_tf("correction", 1, 1, 1, 0.3);
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = r.height = 16;
    r.spacing = 6;
    r.steps_per_slice = 1;  // one sample a plane, its exponent the whole spacing
    r.framebuffer = FramebufferFormat::Rgba32f;
    PreparedScene s = scene_of(make_constant_cube({8, 8, 8}, 1.0f), spec, axis_ortho(), r, pool);
    const uint8_t* t = s.volumes[0].textures.rgba.texel(0, 0, 0);
    ASSERT_EQ(t[3], 77);
    const double a = t[3] / 255.0;
    double previous = -1, worst = 0;
    for (double e : {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 10.0, 50.0, 1e3, 1e6}) {
        GpuFrame f = render_gpu(*ctx, s, {0.5, e});
        ASSERT_EQ(f.frame.planes, 3u);
        ASSERT_TRUE(f.all_finite()) << "exponent " << e;
        const double got = f.at(8, 8).x, expected = 1 - std::pow(1 - a, e * 8.0 / 6.0);
        worst = std::max(worst, std::abs(got - expected));
        EXPECT_NEAR(got, expected, 2e-6 + 1e-4 * expected) << "exponent " << e;
        EXPECT_GT(got, 0.0) << "exponent " << e;
        EXPECT_GE(got, previous) << "not monotone at exponent " << e;
        previous = got;
    }
    EXPECT_EQ(previous, 1.0);
    std::cout << "opacity correction, exponents 1e-6..1e6: worst error " << worst << "\n";

    for (auto [spacing, shift] : {std::pair{1e-3, 0.0}, std::pair{50.0, 0.5}}) {
        RenderSpec rs = r;
        rs.spacing = spacing;
        PreparedScene sc = scene_of(make_constant_cube({8, 8, 8}, 1.0f), spec, axis_ortho(), rs, pool);
        GpuFrame f = render_gpu(*ctx, sc, {shift, std::nullopt});
        ASSERT_TRUE(f.all_finite()) << "spacing " << spacing;
        if (spacing < 1) EXPECT_NEAR(f.frame.planes, 8000u, 1);
        else EXPECT_EQ(f.frame.planes, 1u);
        const double path = 8.0;  // the slabs cut to the box
        int n = 0;
        double err = max_error(
            f, [&](uint32_t x, uint32_t y) { return entry_unit(f.camera, x, y, sc.volumes[0].box, 0.05).has_value(); },
            [&](uint32_t, uint32_t) { return constant_medium(t, path, glm::dvec3(0.0)); }, &n);
        EXPECT_GT(n, 20);
        EXPECT_LE(err, 1.0 / 255) << "spacing " << spacing;
        std::cout << "spacing " << spacing << ": " << f.frame.planes << " planes, max error " << err * 255 << "/255\n";
    }
    expect_no_validation_messages(*ctx);
}

// ---- degenerate and oversized volumes ------------------------------------------------------

// 1x1x1, 1xNxN, Nx1x1 and 5x7x3 (no axis a multiple of 4), in RGBA8 and BC3, oblique
// perspective and along an axis, slicing at 0.05 voxel against the reference marching at
// 0.01 (which samples the decoded texture, so BC3's own error is not counted). Bounds: max
// 12/255 per channel where the ray runs >= 2 spacings through the box (measured worst
// 7.4/255, 12x1x1 oblique: the voxel values jump by up to 100% between neighbours) and
// PSNR > 45 dB over the whole image, silhouettes included (measured worst 51.8 dB).
TEST(Stability, TinyAndOddShapedVolumesMatchReference) {
    auto ctx = make_context();
    WorkerPool pool(2);
    std::string tf = write_tf("odd", R"({"space": "normalized",
        "color": [[0, 1, 0.4, 0.1], [1, 0.2, 0.5, 1]], "opacity": [[0, 0.35], [1, 0.8]]})");
    struct Case {
        std::array<uint32_t, 3> dims;
        double azimuth, elevation;
        bool ortho;
    };
    const std::vector<Case> cases = {
        {{1, 1, 1}, 30, 20, false},  {{1, 1, 1}, 0, 0, true},   {{1, 12, 12}, 30, 20, false},
        {{1, 12, 12}, 90, 0, true},  {{12, 1, 1}, 30, 20, false}, {{12, 1, 1}, 0, 0, true},
        {{5, 7, 3}, 30, 20, false},  {{5, 7, 3}, 0, 90, true},
    };
    double worst = 0, worst_psnr = 1e9;
    for (Encoding enc : {Encoding::Rgba8, Encoding::Bc3})
        for (const Case& c : cases) {
            Volume v;
            v.dims = c.dims;
            v.source = "odd";
            allocate_samples(v, VoxelType::F32);
            for (std::size_t i = 0; i < v.voxel_count(); ++i) v.f32()[i] = float((i * 7919) % 13) / 12.0f;
            VolumeSpec spec;
            spec.tf = tf;
            spec.encoding = enc;
            CameraParams cam;
            cam.azimuth_deg = c.azimuth;
            cam.elevation_deg = c.elevation;
            cam.orthographic = c.ortho;
            RenderSpec r;
            r.width = r.height = 32;
            r.spacing = 0.05;
            r.background = {0.1f, 0.1f, 0.1f};
            r.framebuffer = FramebufferFormat::Rgba32f;
            PreparedScene s = scene_of(std::move(v), spec, cam, r, pool);
            const std::string name = dims_text(c.dims) + " " + encoding_name(enc) + " az " +
                                     std::to_string(int(c.azimuth)) + " el " + std::to_string(int(c.elevation));
            ASSERT_EQ(s.volumes[0].textures.bricks.size(), 1u) << name;
            GpuFrame f = render_gpu(*ctx, s);
            ASSERT_TRUE(f.all_finite()) << name;
            EXPECT_GT(f.frame.planes, 0u) << name;
            ReferenceImage ref = reference_of(s, f.camera, 0.01, pool);
            ImageDiff d = compare_images(f.rgb(), to_float(ref), r.width, r.height);
            int n = 0;
            const double inner =
                max_abs_where_path(f.rgb(), to_float(ref), f.camera, s.volumes[0].box, 2 * r.spacing, &n);
            EXPECT_GT(n, 40) << name;
            // Something was drawn: the image is not all background.
            double drawn = max_error(f, [](uint32_t, uint32_t) { return true; },
                                     [&](uint32_t, uint32_t) { return glm::dvec3(r.background); });
            EXPECT_GT(drawn, 0.1) << name;
            worst = std::max(worst, inner);
            worst_psnr = std::min(worst_psnr, d.psnr);
            std::cout << name << ": " << f.frame.planes << " planes, max " << d.max_abs << "/255 (" << inner
                      << "/255 inside), PSNR " << d.psnr << " dB\n";
            EXPECT_LE(inner, 12.0) << name;
            EXPECT_GT(d.psnr, 45.0) << name;
        }
    std::cout << "tiny/odd volumes: worst max error " << worst << "/255 inside, worst PSNR " << worst_psnr << " dB\n";
    expect_no_validation_messages(*ctx);
}

// 5000x2x2: longer than maxImageDimension3D (4096 on lavapipe), so bricking splits it at the
// device limit. Side-on at the brick seam and end-on through all 5000 voxels, RGBA8 and BC3,
// against the reference (RGBA32F). Bound: max 6/255 (measured side-on 1.5/255 RGBA8,
// 2.3/255 BC3; end-on through 10,000 planes 3.5/255 RGBA8, 3.2/255 BC3: slicing at 0.5
// voxel against marching at 0.1).
TEST(Stability, VolumeLongerThanTheDeviceLimitIsBrickedAndMatchesReference) {
    auto ctx = make_context();
    WorkerPool pool(2);
    const uint32_t max_dim = ctx->max_image_dim_3d();
    const uint32_t n = std::max(5000u, max_dim + 100);
    Volume v;
    v.dims = {n, 2, 2};
    v.source = "long";
    allocate_samples(v, VoxelType::F32);
    // Transparent except a band of 48 voxels around the first seam, which bricking puts at
    // max_dim - 1 (a first brick of max_dim - 1 interior voxels plus its border).
    const uint32_t seam = max_dim - 1;
    for (uint32_t z = 0; z < 2; ++z)
        for (uint32_t y = 0; y < 2; ++y)
            for (uint32_t x = 0; x < n; ++x)
                v.f32()[(z * 2 + y) * n + x] =
                    (x + 24 >= seam && x < seam + 24) ? 0.6f + 0.4f * std::sin(0.4f * float(x) + float(y + 2 * z)) : 0.0f;
    std::string tf = write_tf("long", R"({"space": "normalized",
        "color": [[0, 1, 1, 1], [0.2, 1, 0.3, 0.1], [1, 0.1, 0.4, 1]], "opacity": [[0, 0], [0.1, 0], [0.2, 0.03], [1, 0.12]]})");
    for (Encoding enc : {Encoding::Rgba8, Encoding::Bc3}) {
        VolumeSpec spec;
        spec.tf = tf;
        spec.encoding = enc;
        for (bool end_on : {false, true}) {
            CameraParams cam = axis_ortho();
            RenderSpec r;
            r.spacing = 0.5;
            r.framebuffer = FramebufferFormat::Rgba32f;
            if (end_on) {
                cam.azimuth_deg = 90;  // along x
                r.width = r.height = 16;
            } else {
                r.width = 64;
                r.height = 16;
            }
            PreparedScene s = scene_of(v, spec, cam, r, pool, max_dim);
            const PreparedVolume& pv = s.volumes[0];
            ASSERT_GE(pv.textures.plan.size(), 2u);
            for (const auto& b : pv.textures.plan) EXPECT_LE(b.image_dims[0], max_dim);
            ASSERT_EQ(pv.textures.plan[1].interior_origin[0], seam);
            EXPECT_GE(pv.textures.bricks.size(), 2u);  // the band spans the seam
            if (end_on) {
                fit_ortho(s, 1.5);
            } else {
                fit_ortho(s, 2);
                s.scene.camera.pan = {double(seam) - n / 2.0, 0, 0};  // look at the seam
            }
            GpuFrame f = render_gpu(*ctx, s);
            ASSERT_TRUE(f.all_finite());
            ReferenceImage ref = reference_of(s, f.camera, end_on ? 0.1 : 0.02, pool);
            ImageDiff d = compare_images(f.rgb(), to_float(ref), r.width, r.height);
            double drawn = max_error(f, [](uint32_t, uint32_t) { return true; },
                                     [&](uint32_t, uint32_t) { return glm::dvec3(r.background); });
            EXPECT_GT(drawn, 0.05);
            const std::string name = std::string(encoding_name(enc)) + (end_on ? " end-on" : " side-on at the seam");
            if (enc == Encoding::Bc3 && !end_on) save_pair("long_seam", f, &ref);
            std::cout << "5000x2x2 " << name << ": " << pv.textures.bricks.size() << " bricks, " << f.frame.planes
                      << " planes, max " << d.max_abs << "/255, PSNR " << d.psnr << "\n";
            EXPECT_LE(d.max_abs, 6.0) << name;
        }
    }
    expect_no_validation_messages(*ctx);
}

// ---- voxel values --------------------------------------------------------------------------

// Values at the limits of their type, two per volume (left half / right half), through TFs
// that give the low value red at alpha 0.2 and the high value blue at alpha 0.6: the texels
// must be exactly (51, 0, 0, 51) and (0, 0, 153, 153), and the render along the axis the
// analytic 1 - (1 - a)^8 in each half. u8 0/255, u16 0/65535 with TF points at those values;
// i16 -32768/32767 with TF points at -1000/3000 (clamped to the end points); f32
// -FLT_MAX/FLT_MAX through a normalized TF (the value range overflows float).
// Render bound: 1e-5 (RGBA32F, 16 blends; measured 4.6e-8).
TEST(Stability, VoxelValuesAtTheLimitsOfTheirType) {
    auto ctx = make_context();
    WorkerPool pool(2);
    struct Case {
        VoxelType type;
        float lo, hi, tf_lo, tf_hi;
        const char* space;
    };
    const float fmax = std::numeric_limits<float>::max();
    const std::vector<Case> cases = {
        {VoxelType::U8, 0, 255, 0, 255, "data"},
        {VoxelType::U16, 0, 65535, 0, 65535, "data"},
        {VoxelType::I16, -32768, 32767, -1000, 3000, "data"},
        {VoxelType::F32, -fmax, fmax, 0, 1, "normalized"},
    };
    for (const Case& c : cases) {
        const std::string name = voxel_type_name(c.type);
        VolumeSpec spec;
        spec.tf = write_tf(std::string("limits_") + name,
                           std::string(R"({"space": ")") + c.space + R"(", "color": [[)" + num(c.tf_lo) +
                               ", 1, 0, 0], [" + num(c.tf_hi) + R"(, 0, 0, 1]], "opacity": [[)" + num(c.tf_lo) +
                               ", 0.2], [" + num(c.tf_hi) + ", 0.6]]}");
        spec.encoding = Encoding::Rgba8;
        RenderSpec r;
        r.width = r.height = 32;
        r.spacing = 0.5;
        r.framebuffer = FramebufferFormat::Rgba32f;
        PreparedScene s = scene_of(two_halves(c.type, c.lo, c.hi), spec, axis_ortho(), r, pool);
        const RgbaVolume& rgba = s.volumes[0].textures.rgba;
        const uint8_t* lo = rgba.texel(0, 0, 0);
        const uint8_t* hi = rgba.texel(7, 0, 0);
        EXPECT_EQ(std::vector<int>(lo, lo + 4), (std::vector<int>{51, 0, 0, 51})) << name << " low value";
        EXPECT_EQ(std::vector<int>(hi, hi + 4), (std::vector<int>{0, 0, 153, 153})) << name << " high value";
        GpuFrame f = render_gpu(*ctx, s);
        ASSERT_TRUE(f.all_finite()) << name;
        const SliceBox& box = s.volumes[0].box;
        int n_lo = 0, n_hi = 0;
        double e_lo = max_error(
            f, [&](uint32_t x, uint32_t y) { auto u = entry_unit(f.camera, x, y, box, 0.05); return u && u->x < 0.375; },
            [&](uint32_t, uint32_t) { return constant_medium(lo, 8, glm::dvec3(0.0)); }, &n_lo);
        double e_hi = max_error(
            f, [&](uint32_t x, uint32_t y) { auto u = entry_unit(f.camera, x, y, box, 0.05); return u && u->x > 0.625; },
            [&](uint32_t, uint32_t) { return constant_medium(hi, 8, glm::dvec3(0.0)); }, &n_hi);
        EXPECT_GT(n_lo, 30) << name;
        EXPECT_GT(n_hi, 30) << name;
        EXPECT_LE(e_lo, 1e-5) << name;
        EXPECT_LE(e_hi, 1e-5) << name;
        std::cout << name << " limits: max error " << e_lo << " (low half), " << e_hi << " (high half)\n";
    }
    expect_no_validation_messages(*ctx);
}

// NaN and Inf in float volumes are rejected, and said: an f32 NRRD (raw and gzip) with one
// NaN, +Inf or -Inf voxel fails read_volume with "PATH: 1 voxels are NaN or Inf ...", and so
// does a volume built in memory when it is classified (nothing downstream sees NaN).
TEST(Stability, NanAndInfVoxelsAreRejectedWithTheFileNamed) {
    const float bad_values[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity()};
    const char* names[] = {"nan", "inf", "minus_inf"};
    WorkerPool pool(2);
    for (int k = 0; k < 3; ++k)
        for (bool gzip : {false, true}) {
            Volume v = make_constant_cube({4, 3, 2}, 0.5f);
            v.f32()[7] = bad_values[k];
            const std::string path = output_dir() + "/stability_" + names[k] + (gzip ? "_gz" : "") + ".nrrd";
            write_nrrd(v, path, gzip);
            try {
                read_volume(path, nullptr);
                ADD_FAILURE() << path << " was read";
            } catch (const Error& e) {
                const std::string what = e.what();
                EXPECT_NE(what.find(path), std::string::npos) << what;
                EXPECT_NE(what.find("1 voxels are NaN or Inf"), std::string::npos) << what;
                EXPECT_EQ(what.find('\n'), std::string::npos) << what;
            }
        }
    for (int k = 0; k < 3; ++k) {
        Volume v = make_constant_cube({4, 3, 2}, 0.5f);
        v.f32()[3] = bad_values[k];
        v.source = std::string("in-memory-") + names[k];
        TransferFunction tf = load_transfer_function("grayscale");
        try {
            classify(v, tf, pool);
            ADD_FAILURE() << names[k] << " was classified";
        } catch (const Error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(v.source), std::string::npos) << what;
            EXPECT_NE(what.find("NaN or Inf"), std::string::npos) << what;
        }
    }
}

// ---- views ---------------------------------------------------------------------------------

namespace {
std::string phantom_tf() {
    return write_tf("views", R"({"space": "normalized",
        "color": [[0, 0.2, 0.4, 1], [0.5, 1, 0.8, 0.3], [1, 1, 1, 1]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
}
}  // namespace

// A 24^3 Shepp-Logan phantom from exact axis views (azimuth 0 and 90, elevation +-90), along
// the box diagonal (perspective and orthographic), with the eye inside the box, with the near
// plane cutting the box (eye outside, corners behind it), at fov 1 and 170 degrees and
// orthographic, against the reference (which starts at the near plane like the GPU).
// Bounds: max 10/255 and PSNR > 38 dB (default RGBA16F target; measured worst max 5.1/255 at
// fov 1, worst PSNR 42.7 dB with the near plane cutting the box; the error is the slicing at
// 0.25 voxel against marching at 0.02 plus the RGBA16F rounding). At zoom 1 and fov 170 the
// box covers only the middle of the picture; see the next test for rays far off axis.
// Axis views also have exactly 24 / 0.25 = 96 planes.
TEST(Stability, ExtremeViewsMatchReference) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = phantom_tf();
    spec.encoding = Encoding::Rgba8;
    struct View {
        const char* name;
        CameraParams cam;
        bool axis;
    };
    auto view = [](double az, double el, double zoom, double fov, bool ortho) {
        CameraParams c;
        c.azimuth_deg = az;
        c.elevation_deg = el;
        c.zoom = zoom;
        c.fov_deg = fov;
        c.orthographic = ortho;
        return c;
    };
    const double diagonal_el = std::atan(1 / std::sqrt(2.0)) * 180 / 3.14159265358979323846;
    const std::vector<View> views = {
        {"azimuth 0", view(0, 0, 1, 30, false), true},
        {"azimuth 90", view(90, 0, 1, 30, false), true},
        {"elevation 90", view(0, 90, 1, 30, false), true},
        {"elevation -90", view(0, -90, 1, 30, false), true},
        {"azimuth 0 ortho", view(0, 0, 1, 30, true), true},
        {"diagonal", view(45, diagonal_el, 1, 30, false), false},
        {"diagonal ortho", view(45, diagonal_el, 1, 30, true), false},
        {"eye inside", view(30, 20, 10, 30, false), false},
        {"near plane cuts", view(30, 20, 4.6, 30, false), false},
        {"fov 1", view(30, 20, 1, 1, false), false},
        {"fov 170", view(30, 20, 1, 170, false), false},
        {"orthographic", view(30, 20, 1, 30, true), false},
    };
    double worst = 0, worst_psnr = 1e9;
    for (const View& vw : views) {
        RenderSpec r;
        r.width = r.height = 48;
        r.spacing = 0.25;
        r.background = {0.1f, 0.1f, 0.1f};
        PreparedScene s = scene_of(make_shepp_logan_3d(24), spec, vw.cam, r, pool);
        GpuFrame f = render_gpu(*ctx, s);
        ASSERT_TRUE(f.all_finite()) << vw.name;
        const Camera& cam = f.camera;
        // Check the geometry each view claims.
        const SliceBox& box = s.volumes[0].box;
        glm::dvec3 eye_unit(glm::inverse(box.unit_to_world) * glm::dvec4(cam.eye, 1.0));
        const bool eye_inside = glm::all(glm::greaterThan(eye_unit, glm::dvec3(0.0))) &&
                                glm::all(glm::lessThan(eye_unit, glm::dvec3(1.0)));
        double nearest = std::numeric_limits<double>::max();
        for (int i = 0; i < 8; ++i)
            nearest = std::min(nearest, glm::dot(cam.forward, glm::dvec3(box.unit_to_world *
                                                                          glm::dvec4(i & 1, (i >> 1) & 1, (i >> 2) & 1, 1.0)) -
                                                                     cam.eye));
        if (std::string(vw.name) == "eye inside") {
            EXPECT_TRUE(eye_inside);
        }
        if (std::string(vw.name) == "near plane cuts") {
            EXPECT_FALSE(eye_inside);
            EXPECT_LT(nearest, cam.near_plane) << "the near plane does not cut the box";
        }
        if (vw.axis) {  // 24 voxels at 0.25: 96 steps, in slices of steps_per_slice (and one slab cut at each end)
            EXPECT_GE(f.frame.planes * f.frame.steps_per_slice, 96u) << vw.name;
            EXPECT_LE(f.frame.planes, 96u / f.frame.steps_per_slice + 2) << vw.name;
        }
        ReferenceImage ref = reference_of(s, cam, 0.02, pool);
        ImageDiff d = compare_images(f.rgb(), to_float(ref), r.width, r.height);
        double drawn = max_error(f, [](uint32_t, uint32_t) { return true; },
                                 [&](uint32_t, uint32_t) { return glm::dvec3(r.background); });
        EXPECT_GT(drawn, 0.05) << vw.name;
        std::string file = vw.name;
        std::replace(file.begin(), file.end(), ' ', '_');
        save_pair("view_" + file, f, &ref);
        std::cout << vw.name << ": " << f.frame.planes << " planes, max " << d.max_abs << "/255, PSNR " << d.psnr
                  << " dB\n";
        worst = std::max(worst, d.max_abs);
        worst_psnr = std::min(worst_psnr, d.psnr);
        EXPECT_LE(d.max_abs, 10.0) << vw.name;
        EXPECT_GT(d.psnr, 38.0) << vw.name;
    }
    std::cout << "views: worst max " << worst << "/255, worst PSNR " << worst_psnr << " dB\n";
    expect_no_validation_messages(*ctx);
}

// A 170-degree field of view with the eye inside the phantom (zoom 4): rays reach 86 degrees
// off the view axis. DESIGN LIMITATION of planar view-aligned slices, not a bug: the planes
// are `spacing` apart along the view axis, so a ray theta off axis meets them spacing/cos(theta)
// apart - 3.6 voxels at 86 degrees and spacing 0.25 - and undersamples the volume there
// (measured max 58/255 on rays beyond 75 degrees; 1.6/255 below 60 degrees). The opacity is
// corrected for that longer distance (1/cos theta in the shader), so the error is sampling
// only and converges as the spacing shrinks (measured 58, 16.7, 4.2, 1.2 /255 at spacing 0.25,
// 0.1, 0.05, 0.02). Asserted: finite; at spacing 0.25, rays under 60 degrees within 8/255;
// at spacing 0.05, every ray within 8/255; the worst error at 0.05 below a quarter of that at
// 0.25. Users of very wide fields of view need a finer spacing.
TEST(Stability, WideFieldOfViewFromInsideConvergesWithSpacing) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = phantom_tf();
    spec.encoding = Encoding::Rgba8;
    double worst[2] = {0, 0}, worst_under_60 = 0;
    const double spacings[2] = {0.25, 0.05};
    for (int k = 0; k < 2; ++k) {
        CameraParams c;
        c.azimuth_deg = 30;
        c.elevation_deg = 20;
        c.zoom = 4;
        c.fov_deg = 170;
        RenderSpec r;
        r.width = r.height = 48;
        r.spacing = spacings[k];
        r.framebuffer = FramebufferFormat::Rgba32f;
        r.background = {0.1f, 0.1f, 0.1f};
        PreparedScene s = scene_of(make_shepp_logan_3d(24), spec, c, r, pool);
        GpuFrame f = render_gpu(*ctx, s);
        ASSERT_TRUE(f.all_finite());
        glm::dvec3 eye_unit(glm::inverse(s.volumes[0].box.unit_to_world) * glm::dvec4(f.camera.eye, 1.0));
        EXPECT_TRUE(glm::all(glm::greaterThan(eye_unit, glm::dvec3(0.0))) &&
                    glm::all(glm::lessThan(eye_unit, glm::dvec3(1.0))));
        ReferenceImage ref = reference_of(s, f.camera, 0.01, pool);
        const std::vector<float> g = f.rgb(), rf = to_float(ref);
        double widest = 0;
        for (uint32_t y = 0; y < r.height; ++y)
            for (uint32_t x = 0; x < r.width; ++x) {
                const double theta = std::acos(glm::dot(pixel_ray(f.camera, x, y).dir, f.camera.forward)) * 180 /
                                     3.14159265358979323846;
                widest = std::max(widest, theta);
                for (int ch = 0; ch < 3; ++ch) {
                    std::size_t i = 3 * (std::size_t(y) * r.width + x) + std::size_t(ch);
                    double e = 255 * std::abs(double(g[i]) - double(rf[i]));
                    worst[k] = std::max(worst[k], e);
                    if (k == 0 && theta < 60) worst_under_60 = std::max(worst_under_60, e);
                }
            }
        EXPECT_GT(widest, 85.0);
        save_pair("fov170_inside_spacing_" + std::to_string(spacings[k]), f, &ref);
        std::cout << "fov 170, eye inside, spacing " << spacings[k] << ": " << f.frame.planes << " planes, max "
                  << worst[k] << "/255 (rays up to " << widest << " degrees off axis)\n";
    }
    std::cout << "  spacing 0.25, rays under 60 degrees: max " << worst_under_60 << "/255\n";
    EXPECT_LE(worst_under_60, 8.0);
    EXPECT_LE(worst[1], 8.0);
    EXPECT_LT(worst[1], worst[0] / 4);
    expect_no_validation_messages(*ctx);
}

// ---- transfer functions --------------------------------------------------------------------

// All transparent: every brick is empty and nothing is drawn, and when the bricks are forced
// to be drawn the shader discards every fragment (alpha 0 must not become 0/0 = NaN): the
// image equals the background exactly in RGBA32F, RGBA16F (0.25, 0.375, 0.75 are exact in
// half floats) and RGBA8 (the 8-bit clear value; no ties at x.5/255). Bound: 0, measured 0.
TEST(Stability, AllTransparentTransferFunctionGivesTheBackgroundExactly) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = constant_tf("transparent", 1, 1, 1, 0);
    spec.encoding = Encoding::Rgba8;
    for (FramebufferFormat fb : {FramebufferFormat::Rgba32f, FramebufferFormat::Rgba16f, FramebufferFormat::Rgba8})
        for (bool forced : {false, true}) {
            RenderSpec r;
            r.width = r.height = 24;
            r.framebuffer = fb;
            r.background = {0.25f, 0.375f, 0.75f};
            CameraParams cam;
            PreparedScene s = scene_of(make_shepp_logan_3d(16), spec, cam, r, pool);
            EXPECT_TRUE(s.volumes[0].textures.bricks.empty());
            if (forced) {
                PrepareOptions every;
                every.skip_empty = false;
                s.volumes[0].textures =
                    *make_textures(s.volumes[0], {Encoding::Rgba8, Bc3Quality::Balanced, s.volumes[0].textures.tf},
                                   every, pool);
                ASSERT_EQ(s.volumes[0].textures.bricks.size(), 1u);
                s.scene.render.occupancy_cell = 0;  // and no empty-space skipping either
            }
            GpuFrame f = render_gpu(*ctx, s);
            if (forced) {
                EXPECT_GT(f.frame.planes, 0u);
            }
            glm::dvec4 bg(r.background, 1.0);
            if (fb == FramebufferFormat::Rgba8)
                for (int c = 0; c < 3; ++c) bg[c] = std::round(bg[c] * 255) / 255;
            std::size_t off = 0;
            for (std::size_t i = 0; i < f.rgba.size(); ++i)
                if (double(f.rgba[i]) != (fb == FramebufferFormat::Rgba8 ? double(float(bg[int(i % 4)])) : bg[int(i % 4)]))
                    ++off;
            EXPECT_EQ(off, 0u) << framebuffer_name(fb) << (forced ? " (bricks drawn)" : "");
        }
    expect_no_validation_messages(*ctx);
}

// A step between two adjacent values: a u8 volume of 100 (left half) and 101 (right half),
// TF opacity 0 up to 100 and 0.6 from 101 (a true step at 100.5), colour red -> green. The
// 100 half renders as the background exactly (its texels are alpha 0: bound 0, measured 0);
// the 101 half as green at 1 - 0.4^8 over the background (bound 1e-5, measured 6e-9).
TEST(Stability, TransferFunctionStepBetweenAdjacentValues) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = write_tf("step", R"({"space": "data",
        "color": [[0, 1, 0, 0], [100, 1, 0, 0], [101, 0, 1, 0], [255, 0, 1, 0]],
        "opacity": [[0, 0], [100.5, 0], [100.5, 0.6], [255, 0.6]]})");
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = r.height = 32;
    r.spacing = 0.5;
    r.framebuffer = FramebufferFormat::Rgba32f;
    r.background = {0.2f, 0.2f, 0.2f};
    PreparedScene s = scene_of(two_halves(VoxelType::U8, 100, 101), spec, axis_ortho(), r, pool);
    const uint8_t* lo = s.volumes[0].textures.rgba.texel(0, 0, 0);
    const uint8_t* hi = s.volumes[0].textures.rgba.texel(7, 0, 0);
    EXPECT_EQ(std::vector<int>(lo, lo + 4), (std::vector<int>{0, 0, 0, 0}));
    EXPECT_EQ(std::vector<int>(hi, hi + 4), (std::vector<int>{0, 153, 0, 153}));
    GpuFrame f = render_gpu(*ctx, s);
    ASSERT_TRUE(f.all_finite());
    const SliceBox& box = s.volumes[0].box;
    const glm::dvec3 bg(r.background);
    int n_lo = 0, n_hi = 0;
    double e_lo = max_error(
        f, [&](uint32_t x, uint32_t y) { auto u = entry_unit(f.camera, x, y, box, 0.05); return u && u->x < 0.375; },
        [&](uint32_t, uint32_t) { return bg; }, &n_lo);
    double e_hi = max_error(
        f, [&](uint32_t x, uint32_t y) { auto u = entry_unit(f.camera, x, y, box, 0.05); return u && u->x > 0.625; },
        [&](uint32_t, uint32_t) { return constant_medium(hi, 8, bg); }, &n_hi);
    EXPECT_GT(n_lo, 30);
    EXPECT_GT(n_hi, 30);
    EXPECT_EQ(e_lo, 0.0);
    EXPECT_LE(e_hi, 1e-5);
    std::cout << "TF step 100|101: max error " << e_lo << " (value 100), " << e_hi << " (value 101)\n";
    expect_no_validation_messages(*ctx);
}

// Scalar encodings on the GPU against their own truth: the CPU reference that classifies,
// shades and projects the original scalars (render/reference_renderer.h). Bounds are stated
// with the values measured on lavapipe (Mesa 22.3, RGBA32F target: --framebuffer auto).
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <iostream>

#include <gtest/gtest.h>

#include "classify/scalar_fields.h"
#include "classify/tf_tables.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "scene_support.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "viewer/viewer_scene.h"
#include "volume/phantoms.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

using namespace voltex;
using namespace voltex::test;

namespace {

struct Measured {
    ImageDiff diff;
    HeadlessResult result;
};

Measured against_reference(VulkanContext& ctx, const PreparedScene& s, double step, WorkerPool& pool,
                           const std::string& name) {
    Measured m;
    m.result = render_headless(ctx, s, pool);
    ReferenceImage ref = render_scene_reference(s, m.result.camera, step, pool);
    m.diff = compare_with_reference(m.result.picture, ref);
    write_png_rgba8(output_dir() + "/" + name + "_gpu.png", m.result.picture);
    write_png_rgba8(output_dir() + "/" + name + "_reference.png",
                    rgba8_from_rgb(std::vector<float>(ref.rgb.begin(), ref.rgb.end()), ref.width, ref.height));
    std::cout << name << ": PSNR " << m.diff.psnr << " dB, max " << m.diff.max_abs << "\n";
    return m;
}

Volume engine_crop() {
    Volume engine = read_volume(shared_data("engine.nii.gz"), ReadOptions{});
    return crop(engine, {80, 80, 32}, {64, 64, 48});
}

CameraParams oblique() {
    CameraParams cam;
    cam.azimuth_deg = -40;
    cam.elevation_deg = 30;
    return cam;
}

// The engine crop as `e` through the grayscale TF, seen obliquely at 96x96 and spacing 0.5,
// with the test's own settings on top.
PreparedScene engine_scene(Encoding e, const std::function<void(RenderSpec&)>& settings, WorkerPool& pool) {
    VolumeSpec spec;
    spec.tf = "grayscale";
    spec.encoding = e;
    RenderSpec r;
    r.width = r.height = 96;
    r.spacing = 0.5;
    settings(r);
    return scene_of(spec, engine_crop(), oblique(), r, pool);
}

}  // namespace

// Every scalar encoding, post-classified and pre-integrated, unshaded and shaded, on a crop of
// the engine CT against the reference of the original voxels.
TEST(ScalarRender, EveryScalarEncodingMatchesItsReference) {
    VOLTEX_REQUIRE_FILE(shared_data("engine.nii.gz"));
    auto ctx = make_context();
    WorkerPool pool;
    struct Case {
        Encoding e;
        bool preint, shading;
        double min_psnr;
    };
    // Bounds about 2 dB under what was measured (96x96, spacing 0.5, reference step 0.05):
    // r16 50.0 / 61.0 (pre-integrated), r8 60.7, bc4 48.5 / 53.5, bc3-gradient unshaded 53.5
    // (its alpha half is bc4's block); shaded: r16 59.1, bc4 47.3 (gradients in the shader
    // from BC4 scalars), bc3-gradient 39.8 (the RGB565 blocks of the stored gradient). The
    // crop's faces cut through the engine: pre-integrated slabs end there exactly (before
    // they ran up to half a slice past them, and r16 pre-integrated measured 50.0).
    const Case cases[] = {
        {Encoding::R16, false, false, 48}, {Encoding::R16, true, false, 59}, {Encoding::R8, true, false, 58},
        {Encoding::Bc4, false, false, 46}, {Encoding::Bc4, true, false, 51}, {Encoding::Bc3Gradient, true, false, 51},
        {Encoding::R16, true, true, 57},   {Encoding::Bc4, true, true, 45},  {Encoding::Bc3Gradient, true, true, 37.5},
    };
    for (const Case& c : cases) {
        PreparedScene s = engine_scene(c.e, [&](RenderSpec& r) {
            r.preintegrated = c.preint;
            r.shading.enabled = c.shading;
        }, pool);
        const std::string name = std::string(encoding_name(c.e)) + (c.preint ? "_preint" : "_post") +
                                 (c.shading ? "_shaded" : "");
        Measured m = against_reference(*ctx, s, 0.05, pool, name);
        EXPECT_GT(m.diff.psnr, c.min_psnr) << name << ", max " << m.diff.max_abs;
    }
    expect_no_validation_messages(*ctx);
}

// A sphere lit by the headlight is Lambert's cosine: with ambient 0, diffuse 1, specular 0
// and an orthographic view, a pixel at distance rho from the centre shows sqrt(1 - rho^2/R^2)
// of the colour. The TF is an opaque step at the surface's iso-value, so each pixel is the
// first sample past the surface, shaded with the gradient there. Over the disc inside 0.9 R
// (the rim's normals turn within a voxel).
TEST(ScalarRender, ShadedSphereIsLambertian) {
    auto ctx = make_context();
    WorkerPool pool;
    const uint32_t n = 48;
    const double radius = 18;  // voxels
    Volume v = make_constant_cube({n, n, n}, 0.0f);
    for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
            for (uint32_t x = 0; x < n; ++x) {
                const double r = glm::length(glm::dvec3(x, y, z) + 0.5 - double(n) / 2);
                // A surface two voxels wide, so central differences give the radial normal.
                v.f32()[(std::size_t(z) * n + y) * n + x] = float(std::clamp((radius - r) / 2 + 0.5, 0.0, 1.0));
            }
    const std::string tf = write_tf("opaque_sphere", R"({"space": "normalized",
        "color": [[0, 1, 1, 1], [1, 1, 1, 1]], "opacity": [[0, 0], [0.5, 0], [0.5, 1], [1, 1]]})");
    CameraParams cam;
    cam.azimuth_deg = 0;
    cam.elevation_deg = 0;
    cam.orthographic = true;
    for (Encoding e : {Encoding::R16, Encoding::Bc3Gradient}) {
        VolumeSpec spec;
        spec.tf = tf;
        spec.encoding = e;
        RenderSpec r;
        r.width = r.height = 97;
        r.spacing = 0.25;
        r.shading = {true, 0.0f, 1.0f, 0.0f, 10.0f};
        PreparedScene s = scene_of(spec, v, cam, r, pool);
        HeadlessResult res = render_headless(*ctx, s, pool);
        write_png_rgba8(output_dir() + "/sphere_" + encoding_name(e) + ".png", res.picture);
        // The scene spans the cube's diagonal: pixel size from the orthographic extent.
        const double half_extent = s.radius / cam.zoom;  // world units over half the image height
        const double pixel = 2 * half_extent / r.height, world_radius = radius * s.delta0;
        double sum = 0, worst = 0;
        int count = 0;
        for (uint32_t py = 0; py < r.height; ++py)
            for (uint32_t px = 0; px < r.width; ++px) {
                const double dx = (px + 0.5 - r.width / 2.0) * pixel, dy = (py + 0.5 - r.height / 2.0) * pixel;
                const double rho = std::sqrt(dx * dx + dy * dy) / world_radius;
                if (rho > 0.9) continue;
                const double expected = 255 * std::sqrt(1 - rho * rho);
                const double got = res.picture.rgba[4 * (std::size_t(py) * r.width + px)];
                sum += std::abs(got - expected);
                worst = std::max(worst, std::abs(got - expected));
                ++count;
            }
        std::cout << encoding_name(e) << ": mean |error| " << sum / count << "/255, max " << worst << " over " << count
                  << " pixels\n";
        ASSERT_GT(count, 1000);
        // Bounds: the surface is sampled every quarter voxel and its normal filtered from
        // voxels; bc3-gradient adds the RGB565 blocks of the stored gradient. Measured: r16
        // (gradient in the shader) mean 3.7, max 10.1; bc3-gradient mean 6.4, max 27.5.
        const bool stored = e == Encoding::Bc3Gradient;
        EXPECT_LT(sum / count, stored ? 8.0 : 5.0) << encoding_name(e);
        EXPECT_LT(worst, stored ? 35.0 : 14.0) << encoding_name(e);
    }
    expect_no_validation_messages(*ctx);
}

// A TF edit in a scalar encoding rewrites the TF tables only: no device allocation, no
// encode, and the next render is the reference image of the new TF (and the render of a
// scene prepared with it from the start).
TEST(ScalarRender, TfEditChangesNoAllocationAndShowsTheNewTf) {
    auto ctx = make_context();
    WorkerPool pool(2);
    Scene scene = default_scene();
    scene.render.width = scene.render.height = 96;
    scene.render.shading.enabled = false;
    scene.volumes[0].encoding = Encoding::Bc4;
    ViewerScene vs = load_viewer_scene(*ctx, scene, pool);
    const auto entries_before = ctx->ledger().entries();
    const uint64_t bytes_before = ctx->ledger().total();
    TransferFunction edited = load_transfer_function("ct-soft-tissue");
    ASSERT_EQ(tf_edit_cost(vs, 0, edited, Encoding::Bc4), TfEditCost::TablesOnly);
    apply_tf_tables(*ctx, vs, 0, edited);
    write_preintegration(*ctx, vs.gpu, vs.prepared, scene.render.spacing * vs.prepared.delta0, pool);
    const auto entries_after = ctx->ledger().entries();
    ASSERT_EQ(entries_after.size(), entries_before.size());
    for (std::size_t i = 0; i < entries_after.size(); ++i) EXPECT_EQ(entries_after[i].id, entries_before[i].id);
    EXPECT_EQ(ctx->ledger().total(), bytes_before);

    const RenderSpec& r = scene.render;
    const FramebufferChoice fb = target_format(*ctx, vs.prepared);
    Renderer renderer(*ctx, {r.width, r.height, fb.format, r.background});
    renderer.set_modes(render_modes(r));
    renderer.set_scene(draw_volumes(vs.prepared, vs.gpu), visible_boxes(vs));
    const Camera cam = scene_camera(vs.prepared);
    renderer.render(cam, vs.prepared.centre, r.spacing * vs.prepared.delta0, vs.prepared.delta0);
    const Rgba8Image edited_picture = renderer.read_back();

    Scene fresh = scene;
    fresh.volumes[0].tf = "ct-soft-tissue";
    PreparedScene direct = prepare_scene(fresh, pool);
    const HeadlessResult direct_result = render_headless(*ctx, direct, pool);
    EXPECT_EQ(compare_images(edited_picture, direct_result.picture).max_abs, 0.0)
        << "the edited TF must show what a scene prepared with it shows";
    ReferenceImage ref = render_scene_reference(direct, cam, 0.05, pool);
    ImageDiff d = compare_with_reference(edited_picture, ref);
    std::cout << "after the edit: PSNR " << d.psnr << " dB against the reference of the new TF\n";
    EXPECT_GT(d.psnr, 38.0);
    expect_no_validation_messages(*ctx);
}
// The window rule on a 16-bit volume whose TF looks at 1% of its range: the window narrows
// to the TF's support and its margin, so the 8-bit encodings keep 13x the precision there.
// Against the reference, r8 and bc4 over the window beat them over the whole range, and r8
// comes close to r16 (every value exact).
TEST(ScalarRender, WindowRuleKeepsPrecisionWhereANarrowTfLooks) {
    auto ctx = make_context();
    WorkerPool pool;
    const uint32_t n = 48;
    Volume v = make_constant_cube({n, n, n}, 0.0f);
    for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
            for (uint32_t x = 0; x < n; ++x)  // smooth, 2768 .. 62768
                v.f32()[(std::size_t(z) * n + y) * n + x] =
                    float(std::round(32768 + 30000 * std::sin(0.11 * x) * std::cos(0.07 * y + 0.05 * z)));
    v = convert_type(v, VoxelType::U16);
    const std::string tf = write_tf("narrow", R"({"space": "data",
        "color": [[0, 1, 0.8, 0.6], [65535, 1, 0.8, 0.6]],
        "opacity": [[0, 0], [30000, 0], [30300, 0.5], [30600, 0], [65535, 0]]})");
    const ValueRange range = value_range(v);
    const ScalarWindow w = scalar_window(load_transfer_function(tf), range, 8);
    std::cout << "window " << w.lo << " .. " << w.hi << " of " << range.min << " .. " << range.max << "\n";
    EXPECT_EQ(w.lo, 30000 - 6 * 600.0);
    EXPECT_EQ(w.hi, 30600 + 6 * 600.0);
    EXPECT_EQ(scalar_window(load_transfer_function(tf), range, 16).lo, double(range.min));  // r16: the whole range
    std::map<std::pair<Encoding, bool>, double> psnr;
    for (Encoding e : {Encoding::R16, Encoding::R8, Encoding::Bc4})
        for (bool whole : {false, true}) {
            if (e == Encoding::R16 && whole) continue;
            VolumeSpec spec;
            spec.tf = tf;
            spec.encoding = e;
            RenderSpec r;
            r.width = r.height = 96;
            PrepareOptions o;
            o.whole_range_window = whole;
            PreparedScene s = scene_of(spec, v, oblique(), r, pool, o);
            const ScalarWindow expected = e == Encoding::R16 || whole ? ScalarWindow{range.min, range.max} : w;
            EXPECT_EQ(s.volumes[0].textures.window, expected);
            const std::string name = std::string("narrow_") + encoding_name(e) + (whole ? "_whole_range" : "_window");
            psnr[{e, whole}] = against_reference(*ctx, s, 0.05, pool, name).diff.psnr;
        }
    // Bounds with what was measured: r16 44.2 dB; r8 45.9 over the window, 33.6 over the
    // whole range; bc4 34.7 over the window (its blocks hold 8 levels, and this field changes
    // fast), 29.3 over the whole range.
    const double r16 = psnr[{Encoding::R16, false}], r8_window = psnr[{Encoding::R8, false}];
    const double r8_whole = psnr[{Encoding::R8, true}], bc4_window = psnr[{Encoding::Bc4, false}];
    const double bc4_whole = psnr[{Encoding::Bc4, true}];
    EXPECT_GT(r8_window, r16 - 2);
    EXPECT_GT(r8_window, r8_whole + 3);
    EXPECT_GT(bc4_window, bc4_whole + 1);
    expect_no_validation_messages(*ctx);
}

// MIP of a constant cube is its value: window/level 0..1 shows it as that grey, and the
// rays that miss it show the background.
TEST(ScalarRender, MipOfTheAnalyticCubeIsItsValue) {
    auto ctx = make_context();
    WorkerPool pool;
    for (Encoding e : {Encoding::R16, Encoding::Bc4}) {
        VolumeSpec spec;
        spec.tf = "grayscale";
        spec.encoding = e;
        RenderSpec r;
        r.width = r.height = 33;
        r.blend = BlendMode::Mip;
        r.window_level = WindowLevel{0.5, 1.0};
        r.background = {0.1f, 0.2f, 0.3f};
        CameraParams cam;
        cam.azimuth_deg = 20;
        cam.elevation_deg = 10;
        cam.zoom = 0.7;
        PreparedScene s = scene_of(spec, make_constant_cube({24, 24, 24}, 0.7f), cam, r, pool);
        HeadlessResult res = render_headless(*ctx, s, pool);
        const uint8_t* centre = &res.picture.rgba[4 * (16 * 33 + 16)];
        const uint8_t* corner = &res.picture.rgba[0];
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(centre[c], 0.7 * 255, 1.0) << encoding_name(e);
            EXPECT_NEAR(corner[c], r.background[c] * 255, 0.5) << encoding_name(e);
        }
    }
    expect_no_validation_messages(*ctx);
}

// MIP and MinIP of a real volume are the reference's largest and smallest value along each
// ray, through the same window/level.
TEST(ScalarRender, MipAndMinIpOfARealVolumeMatchTheReference) {
    VOLTEX_REQUIRE_FILE(shared_data("engine.nii.gz"));
    auto ctx = make_context();
    WorkerPool pool;
    for (BlendMode b : {BlendMode::Mip, BlendMode::MinIp, BlendMode::Average})
        for (Encoding e : {Encoding::R16, Encoding::Bc4}) {
            PreparedScene s = engine_scene(e, [&](RenderSpec& r) {
                r.blend = b;
                r.window_level = WindowLevel{128, 256};
            }, pool);
            const std::string name = std::string(blend_name(b)) + "_" + encoding_name(e);
            Measured m = against_reference(*ctx, s, 0.1, pool, name);
            ReferenceImage ref = render_scene_reference(s, m.result.camera, 0.1, pool);
            const RenderSpec& r = s.scene.render;
            ImageDiff d = compare_images(rgb_from_rgba8(m.result.picture), std::vector<float>(ref.rgb.begin(), ref.rgb.end()),
                                         r.width, r.height, 4.0);
            const double share = double(d.pixels_over_tolerance) / (r.width * r.height);
            std::cout << "  " << 100 * share << "% of pixels off by more than 4/255\n";
            // Bounds: sampling every half voxel against every tenth misses the peak of a thin
            // bright structure by a few levels (MIP more than MinIP, the average hardly), and
            // bc4 adds its blocks; the pixels far off are the silhouette, where a ray grazing
            // the box meets a slice but no reference step or the other way round. Measured:
            // over 4/255 on 2.8 / 1.8 / 0.2% of the pixels with r16 (MIP / MinIP / average),
            // 4.1 / 2.6 / 0.4% with bc4; PSNR 35.2 to 35.9 dB.
            EXPECT_LT(share, e == Encoding::R16 ? 0.04 : 0.055) << name;
            EXPECT_GT(m.diff.psnr, 34.0) << name;
        }
    expect_no_validation_messages(*ctx);
}

// Pre-integration on a TF with a narrow opacity spike (an iso-surface at the bone's edge):
// bc4 pre-integrated at spacing 2 is within 1 dB of bc4 post-classified at spacing 0.5,
// with a quarter of the steps (an eighth of the slices at two steps a slice).
TEST(ScalarRender, PreintegrationAtSpacingTwoMatchesSpacingHalf) {
    auto ctx = make_context();
    WorkerPool pool;
    const std::string spike = write_tf("spike", R"({"space": "data",
        "color": [[-1000, 1.0, 0.85, 0.7], [3000, 1.0, 0.85, 0.7]],
        "opacity": [[-1000, 0], [340, 0], [400, 0.6], [460, 0], [3000, 0]]})");
    Scene scene = default_scene();
    scene.render.width = scene.render.height = 128;
    scene.render.shading.enabled = false;
    scene.volumes[0].tf = spike;
    scene.volumes[0].encoding = Encoding::Bc4;
    double psnr[2] = {0, 0};
    uint32_t planes[2] = {0, 0}, steps[2] = {0, 0};
    for (int pre = 0; pre < 2; ++pre) {
        Scene sc = scene;
        sc.render.preintegrated = pre == 1;
        sc.render.spacing = pre ? 2.0 : 0.5;
        PreparedScene s = prepare_scene(sc, pool);
        Measured m = against_reference(*ctx, s, 0.05, pool, pre ? "spike_preint_2" : "spike_post_0.5");
        psnr[pre] = m.diff.psnr;
        planes[pre] = m.result.frame.planes;
        steps[pre] = m.result.frame.steps_per_slice;
    }
    EXPECT_GE(psnr[1], psnr[0] - 1.0);
    // A quarter of the steps (slices times the steps each stands for: the default steps a
    // slice follow the spacing), but for a cut slab at each end.
    EXPECT_LE(4 * planes[1] * steps[1], (planes[0] + 8) * steps[0]);
    expect_no_validation_messages(*ctx);
}

// A slice stands for several pre-integrated steps, its slab cut where the data ends: through
// a cube of constant opacity, head on, the path is the cube's depth at any spacing and any
// steps a slice, in one brick or in eight (slabs of neighbouring bricks meet at their faces).
// Cut at the faces, a slab may be any length; uncut (as before two steps a slice), the path
// is a multiple of the slice spacing and this fails from spacing 0.7 with two steps and
// spacing 1.3 with one.
TEST(ScalarRender, PreintegratedSlabsEndWhereTheDataEnds) {
    auto ctx = make_context();
    WorkerPool pool;
    const std::string tf = write_tf("tf_constant_scalar", R"({"space": "normalized",
        "color": [[0, 1, 1, 1], [1, 1, 1, 1]], "opacity": [[0, 0.05], [1, 0.05]]})");
    const uint32_t n = 32;
    const double expected = 1 - std::pow(1 - 0.05, double(n));
    CameraParams cam;
    cam.azimuth_deg = 0;
    cam.elevation_deg = 0;
    cam.orthographic = true;
    for (uint32_t brick : {0u, 16u})
        for (double spacing : {0.7, 1.3, 3.0})
            for (uint32_t steps : {1u, 2u, 3u}) {
                VolumeSpec spec;
                spec.tf = tf;
                spec.encoding = Encoding::R16;
                if (brick) spec.bricking.image_size = {brick, brick, brick};
                RenderSpec r;
                r.width = r.height = 33;
                r.spacing = spacing;
                r.steps_per_slice = steps;
                PreparedScene s = scene_of(spec, make_constant_cube({n, n, n}, 1.0f), cam, r, pool);
                HeadlessResult res = render_headless(*ctx, s, pool);
                const std::string name = "bricks " + std::to_string(brick) + ", spacing " + std::to_string(spacing) +
                                         ", " + std::to_string(steps) + " steps a slice";
                EXPECT_EQ(res.frame.steps_per_slice, steps) << name;
                const uint8_t* centre = &res.picture.rgba[4 * (16 * 33 + 16)];
                for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(centre[ch] / 255.0, expected, 1.0 / 255) << name;
            }
    expect_no_validation_messages(*ctx);
}

// Two steps a slice (the default) draw the image of one step a slice with half the slices:
// on the engine crop, oblique and in perspective, the two renders are within 0.1/255 RMS of
// each other and equally far from the reference. Measured: 53.45 and 53.45 dB (shaded 39.75
// and 39.75), 0.01/255 RMS apart, at most 1/255.
TEST(ScalarRender, TwoStepsASliceDrawTheImageOfOne) {
    VOLTEX_REQUIRE_FILE(shared_data("engine.nii.gz"));
    auto ctx = make_context();
    WorkerPool pool;
    for (bool shading : {false, true}) {
        Measured m[2];
        for (uint32_t steps : {1u, 2u}) {
            PreparedScene s = engine_scene(Encoding::Bc3Gradient, [&](RenderSpec& r) {
                r.steps_per_slice = steps;
                r.shading.enabled = shading;
            }, pool);
            m[steps - 1] = against_reference(*ctx, s, 0.05, pool,
                                             "steps_" + std::to_string(steps) + (shading ? "_shaded" : ""));
        }
        EXPECT_NEAR(m[1].diff.psnr, m[0].diff.psnr, 0.3) << "shading " << shading;
        EXPECT_LE(m[1].result.frame.planes, m[0].result.frame.planes / 2 + 1);
        ImageDiff d = compare_images(rgb_from_rgba8(m[1].result.picture), rgb_from_rgba8(m[0].result.picture), 96, 96);
        std::cout << "steps 2 against 1" << (shading ? ", shaded" : "") << ": RMSE " << d.rmse << ", max " << d.max_abs
                  << "\n";
        EXPECT_LT(d.rmse, 0.1) << "shading " << shading;
    }
    expect_no_validation_messages(*ctx);
}

// Point-sampled slices stand for several steps too: each composites the samples in the middle
// of its STEPS slabs in its shader, and draws the image of one step a slice with an eighth of
// the slices. Pre-classified rgba8 and bc3 and point-sampled bc4 on the engine crop, oblique
// and in perspective, eight steps against one: equally far from the reference (within 0.3 dB)
// and within 0.1/255 RMS of each other. Measured: rgba8 49.41 and 49.41 dB, bc3 47.72 and
// 47.72, bc4 53.39 and 53.39; 0.009-0.010/255 RMS apart, at most 1/255; 27 slices against 206.
TEST(ScalarRender, PointSampledStepsASliceDrawTheImageOfOne) {
    VOLTEX_REQUIRE_FILE(shared_data("engine.nii.gz"));
    auto ctx = make_context();
    WorkerPool pool;
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3, Encoding::Bc4}) {
        Measured m[2];
        for (int k = 0; k < 2; ++k) {
            const uint32_t steps = k == 0 ? 1 : 8;
            PreparedScene s = engine_scene(e, [&](RenderSpec& r) {
                r.preintegrated = false;
                r.steps_per_slice = steps;
            }, pool);
            m[k] = against_reference(*ctx, s, 0.05, pool,
                                     std::string("point_steps_") + encoding_name(e) + "_" + std::to_string(steps));
            EXPECT_EQ(m[k].result.frame.steps_per_slice, steps) << encoding_name(e);
        }
        EXPECT_NEAR(m[1].diff.psnr, m[0].diff.psnr, 0.3) << encoding_name(e);
        EXPECT_LE(m[1].result.frame.planes, m[0].result.frame.planes / 8 + 2) << encoding_name(e);
        ImageDiff d = compare_images(rgb_from_rgba8(m[1].result.picture), rgb_from_rgba8(m[0].result.picture), 96, 96);
        std::cout << encoding_name(e) << " point-sampled, 8 steps against 1: RMSE " << d.rmse << ", max " << d.max_abs
                  << ", planes " << m[1].result.frame.planes << " against " << m[0].result.frame.planes << "\n";
        EXPECT_LT(d.rmse, 0.1) << encoding_name(e);
    }
    expect_no_validation_messages(*ctx);
}

// The table as the shader reads it (straight colour, log2 transmittance) gives back each
// entry's opacity and premultiplied colour at the table's own step (1 - 2^L, and the colour
// times that; within 2e-6, float rounding), a path twice as long the opacity of two slabs in
// a row, and a transparent slab the TF's colour at its mean scalar with L = 0 exactly.
TEST(ScalarRender, PreintegrationTexelsGiveBackTheEntries) {
    WorkerPool pool(2);
    const TransferFunction tf = load_transfer_function("ct-bone");
    const ValueRange data{-1024, 3071};
    const TfTable table = make_tf_table(tf, ScalarWindow{-1024, 3071}, data);
    const PreintegrationTable p = make_preintegration_table(table, 0.5, pool);
    const std::vector<std::array<float, 4>> texels = preintegration_texels(p, table);
    ASSERT_EQ(texels.size(), p.entries.size());
    const uint32_t n = kPreintegrationSize;
    std::size_t transparent = 0, visible = 0;
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            const auto& e = p.entries[std::size_t(j) * n + i];
            const auto& t = texels[std::size_t(j) * n + i];
            ASSERT_LE(t[3], 0.0f);
            if (e[3] <= 0) {
                ++transparent;
                ASSERT_EQ(t[3], 0.0f);
                const Rgba c = evaluate_at(tf, ScalarWindow{-1024, 3071}.from_unit(0.5 * (i + j) / (n - 1)), data);
                EXPECT_NEAR(t[0], c.r, 2e-3) << i << ", " << j;  // the 1-D table's entries are 1/4095 apart
                continue;
            }
            ++visible;
            const double a = 1 - std::exp2(double(t[3]));
            ASSERT_NEAR(a, e[3], 2e-6 + 1e-6 * e[3]) << i << ", " << j;
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(double(t[c]) * a, e[c], 2e-6) << i << ", " << j << ", channel " << c;
            // Twice the path: 1 - (1 - a)^2.
            const double twice = 1 - std::exp2(2.0 * double(t[3]));
            ASSERT_NEAR(twice, 1 - (1 - double(e[3])) * (1 - double(e[3])), 4e-6) << i << ", " << j;
        }
    EXPECT_GT(transparent, 1000u);  // ct-bone hides air and soft tissue
    EXPECT_GT(visible, 1000u);
}

// Each entry of the pre-integration table is the slab integral of the TF along a linear
// ramp of the scalar, here against 10,000 steps of the TF itself (front to back, opacity
// corrected per step): within 1e-4 per channel.
TEST(ScalarRender, PreintegrationTableEntriesAreTheSlabIntegral) {
    const TransferFunction tf = load_transfer_function("ct-bone");
    const ValueRange data{-1024, 3071};
    const ScalarWindow w{-1024, 3071};
    const TfTable table = make_tf_table(tf, w, data);
    for (double exponent : {0.5, 2.0})
        for (auto [sf, sb] : std::vector<std::pair<double, double>>{
                 {0.3, 0.3}, {0.2, 0.4}, {0.4, 0.2}, {0.25, 0.5}, {0.1, 0.9}, {0.9, 0.1}, {0.5, 0.52}}) {
            const auto got = integrate_slab(table, sf, sb, exponent);
            double r = 0, g = 0, b = 0, alpha = 0;
            const int steps = 10000;
            for (int k = 0; k < steps; ++k) {
                const double s = sf + (sb - sf) * (k + 0.5) / steps;
                Rgba c = evaluate_at(tf, w.from_unit(s), data);
                const double a = 1 - std::pow(1 - double(c.a), exponent / steps);
                r += (1 - alpha) * c.r * a, g += (1 - alpha) * c.g * a, b += (1 - alpha) * c.b * a;
                alpha += (1 - alpha) * a;
            }
            EXPECT_NEAR(got[0], r, 1e-4) << sf << " -> " << sb;
            EXPECT_NEAR(got[1], g, 1e-4) << sf << " -> " << sb;
            EXPECT_NEAR(got[2], b, 1e-4) << sf << " -> " << sb;
            EXPECT_NEAR(got[3], alpha, 1e-4) << sf << " -> " << sb;
        }
}

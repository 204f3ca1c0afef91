// Render tests: the Vulkan slice renderer against analytic values, against the CPU
// reference renderer, and the default scene against its golden image. Validation is on;
// any validation message fails the test.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include <gtest/gtest.h>

#include "app/regress_suite.h"
#include "classify/classify.h"
#include "render/blend_probe.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "scene/scene_reference.h"
#include "scene_support.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/image_verdict.h"
#include "util/png_io.h"
#include "volume/phantoms.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

using namespace voltex;
using namespace voltex::test;

namespace {

ReferenceImage reference_of(const PreparedScene& s, double step_voxels, WorkerPool& pool) {
    return render_scene_reference(s, scene_camera(s), step_voxels, pool, ReferenceTruth::Texels);
}

std::vector<float> to_float(const ReferenceImage& r) { return {r.rgb.begin(), r.rgb.end()}; }

void save_pair(const std::string& name, const Rgba8Image& gpu, const ReferenceImage& ref) {
    write_png_rgba8(output_dir() + "/" + name + "_gpu.png", gpu);
    write_png_rgba8(output_dir() + "/" + name + "_reference.png",
                    rgba8_from_rgb(to_float(ref), ref.width, ref.height));
}

}  // namespace

// A constant-density cube seen along an axis: the centre pixel must equal the analytic
// 1 - (1 - a)^(L / D0) at every slice spacing. Bound: 1/255 with an RGBA32F target, and with
// the default (--framebuffer auto, rgba8 and bc3): on lavapipe the blend probe finds half
// floats rounded toward zero and picks RGBA32F. With RGBA16F, lavapipe (Mesa 22.3) rounds
// each blend result toward zero when it stores half floats, a bias that grows with the
// slice count (measured -1.2/255 at 32 slices, -3.2/255 at 128, 152/255 for 158.3 at
// spacing 0.25), so that target is held to 4/255; GPUs that round to nearest do better.
TEST(Render, OpacityCorrectionMatchesAnalyticAtEverySpacing) {
    auto ctx = make_context();
    WorkerPool pool(2);
    std::string tf = write_tf("tf_constant", R"({"space": "normalized",
        "color": [[0, 1, 1, 1], [1, 1, 1, 1]], "opacity": [[0, 0.05], [1, 0.05]]})");
    const uint32_t n = 32;
    const double a = std::round(0.05 * 255) / 255;  // what the RGBA8 texel holds
    const double expected = 1 - std::pow(1 - a, double(n));
    const bool lavapipe = ctx->device_name().find("llvmpipe") != std::string::npos;
    struct Case {
        std::optional<FramebufferFormat> framebuffer;
        Encoding encoding;
        double tolerance;
    };
    const Case cases[] = {{std::nullopt, Encoding::Rgba8, 1.0},
                          {std::nullopt, Encoding::Bc3, 1.0},
                          {FramebufferFormat::Rgba32f, Encoding::Rgba8, 1.0},
                          {FramebufferFormat::Rgba16f, Encoding::Rgba8, 4.0}};
    for (const Case& c : cases)
        for (double spacing : {1.0, 0.5, 0.25}) {
            VolumeSpec spec;
            spec.tf = tf;
            spec.encoding = c.encoding;
            CameraParams cam;
            cam.azimuth_deg = 0;
            cam.elevation_deg = 0;
            cam.orthographic = true;
            RenderSpec r;
            r.width = r.height = 33;
            r.spacing = spacing;
            r.framebuffer = c.framebuffer;
            PreparedScene s = scene_of({{spec, make_constant_cube({n, n, n}, 1.0f)}}, cam, r, pool);
            const std::string name = std::string(c.framebuffer ? framebuffer_name(*c.framebuffer) : "auto") + ", " +
                                     encoding_name(c.encoding) + ", spacing " + std::to_string(spacing);
            if (!c.framebuffer && lavapipe) {
                EXPECT_EQ(probe_half_blend_rounding(*ctx), HalfBlendRounding::TowardZero);
                EXPECT_EQ(target_format(*ctx, s).format, FramebufferFormat::Rgba32f) << name;
            }
            HeadlessResult res = render_headless(*ctx, s, pool);
            // n / spacing steps, in slices of several (and one slab cut at each end).
            const uint32_t steps = uint32_t(std::lround(n / spacing));
            EXPECT_GE(res.frame.planes * res.frame.steps_per_slice, steps) << name;
            EXPECT_LE(res.frame.planes, steps / res.frame.steps_per_slice + 2) << name;
            const uint8_t* centre = &res.picture.rgba[4 * (16 * 33 + 16)];
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_NEAR(centre[ch] / 255.0, expected, c.tolerance / 255) << name << ", channel " << ch;
        }
    expect_no_validation_messages(*ctx);
}

// The Shepp-Logan phantom, perspective and oblique, against the CPU reference.
TEST(Render, PhantomMatchesReference) {
    auto ctx = make_context();
    WorkerPool pool;
    std::string tf = write_tf("tf_phantom", R"({"space": "normalized",
        "color": [[0, 0.2, 0.4, 1], [0.5, 1, 0.8, 0.3], [1, 1, 1, 1]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
    VolumeSpec spec;
    spec.tf = tf;
    spec.encoding = Encoding::Rgba8;
    CameraParams cam;
    cam.azimuth_deg = 35;
    cam.elevation_deg = 25;
    RenderSpec r;
    r.width = r.height = 96;
    r.spacing = 0.25;
    r.background = {0.1f, 0.1f, 0.1f};
    PreparedScene s = scene_of({{spec, make_shepp_logan_3d(48)}}, cam, r, pool);
    HeadlessResult res = render_headless(*ctx, s, pool);
    ReferenceImage ref = reference_of(s, 0.02, pool);
    ImageDiff d = compare_images(rgb_from_rgba8(res.picture), to_float(ref), r.width, r.height);
    save_pair("phantom", res.picture, ref);
    std::cout << "phantom vs reference: PSNR " << d.psnr << " dB, SSIM " << d.ssim << ", max " << d.max_abs << "\n";
    // Bound: slicing at 0.25 voxel vs marching at 0.02 voxel and 8-bit filtering
    // precision on the GPU; measured ~42 dB on lavapipe.
    EXPECT_GT(d.psnr, 36.0) << "rmse " << d.rmse << " max " << d.max_abs;
    EXPECT_GT(d.ssim, 0.97);
    expect_no_validation_messages(*ctx);
}

// A crop of a real CT volume (engine) against the CPU reference.
TEST(Render, RealVolumeCropMatchesReference) {
    const std::string path = shared_data("engine.nii.gz");
    VOLTEX_REQUIRE_FILE(path);
    auto ctx = make_context();
    WorkerPool pool;
    Volume engine = read_volume(path, nullptr);
    Volume c = crop(engine, {80, 80, 32}, {64, 64, 48});
    VolumeSpec spec;
    spec.tf = "grayscale";
    spec.encoding = Encoding::Rgba8;
    CameraParams cam;
    cam.azimuth_deg = -40;
    cam.elevation_deg = 30;
    RenderSpec r;
    r.width = r.height = 96;
    r.spacing = 0.5;
    PreparedScene s = scene_of({{spec, std::move(c)}}, cam, r, pool);
    HeadlessResult res = render_headless(*ctx, s, pool);
    ReferenceImage ref = reference_of(s, 0.05, pool);
    ImageDiff d = compare_images(rgb_from_rgba8(res.picture), to_float(ref), r.width, r.height);
    save_pair("engine_crop", res.picture, ref);
    std::cout << "engine crop vs reference: PSNR " << d.psnr << " dB, SSIM " << d.ssim << ", max " << d.max_abs << "\n";
    EXPECT_GT(d.psnr, 36.0) << "rmse " << d.rmse << " max " << d.max_abs;
    expect_no_validation_messages(*ctx);
}

// The default scene against the golden image made on lavapipe, with the tolerances of its
// case in tests/golden/suite.json (the suite `voltex regress` runs; see docs/ci.md for why
// they are not exact); a diff image is written on failure. VOLTEX_UPDATE_GOLDEN=1 rewrites
// the golden image.
TEST(Render, DefaultSceneMatchesGolden) {
    auto ctx = make_context();
    Scene scene = default_scene();
    WorkerPool pool(scene.render.threads);
    PreparedScene s = prepare_scene(scene, pool);
    HeadlessResult res = render_headless(*ctx, s, pool);
    const Suite suite = load_suite(source_dir() + "/tests/golden/suite.json");
    const SuiteCase& golden_case = find_case(suite, "default_scene");
    const std::string golden = golden_case.golden;
    if (const char* u = std::getenv("VOLTEX_UPDATE_GOLDEN"); u && std::string(u) == "1") {
        write_png_rgba8(golden, res.picture);
        GTEST_SKIP() << "golden image rewritten: " << golden;
    }
    Rgba8Image expected = read_png_rgba8(golden);
    ImageVerdict v = judge_images(expected, res.picture, golden_case.tolerance);
    if (!v.pass) {
        write_png_rgba8(output_dir() + "/default_scene_actual.png", res.picture);
        if (v.same_size)
            write_png_rgba8(output_dir() + "/default_scene_diff.png",
                            marked_diff_image(expected, res.picture, golden_case.tolerance.max_diff));
    }
    EXPECT_TRUE(v.pass) << v.summary << "; images in " << output_dir();
    expect_no_validation_messages(*ctx);
}

// Viewer tests. First the parts that need no window: script parsing, TF edits, the camera
// controller, the background encoder. Then `voltex view` itself under Xvfb with lavapipe and
// the validation layer on: scripted input, screenshots compared with `voltex render` of the
// same camera and settings, resize and minimise, TF edits, and a clean exit.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sys/wait.h>
#include <thread>

#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "classify/transfer_function.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "scene/gpu_scene.h"
#include "viewer/background_encoder.h"
#include "viewer/camera_controller.h"
#include "viewer/progressive_renderer.h"
#include "viewer/tf_edit.h"
#include "viewer/viewer_scene.h"
#include "viewer/viewer_script.h"
#include "volume/phantoms.h"

using namespace voltex;
using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

// --- helpers for the end-to-end runs ------------------------------------------------------

// How to reach a display: a private Xvfb per run (xvfb-run -a picks a free server number),
// or the session's own display. Empty optional: no display at all.
std::optional<std::string> display_prefix() {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") == 0)
        return std::string("xvfb-run -a -s \"-screen 0 1280x1024x24\" ");
    if (std::getenv("DISPLAY")) return std::string();
    return std::nullopt;
}

#define VOLTEX_REQUIRE_DISPLAY()                                                         \
    do {                                                                                 \
        VOLTEX_REQUIRE(display_prefix(), "xvfb-run or a DISPLAY (the viewer is not run)"); \
    } while (0)

std::string out_path(const std::string& name) { return output_dir() + "/viewer_" + name; }

// `voltex view` with validation on and the script given; fails the test unless the exit is
// clean: status 0 and not one validation message (teardown included).
CommandRun view(const std::string& name, const std::string& args, const std::string& script) {
    const std::string script_path = out_path(name + ".script");
    std::ofstream(script_path) << script;
    CommandRun r = run_command("VOLTEX_VALIDATION=1 " + *display_prefix() + VOLTEX_CLI + " view " + args + " --script " +
                      script_path);
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out.find("Vulkan validation"), std::string::npos) << r.out;
    return r;
}

Rgba8Image render(const std::string& name, const std::string& args) {
    const std::string png = out_path(name + "_render.png");
    CommandRun r = run_command("VOLTEX_VALIDATION=1 " + std::string(VOLTEX_CLI) + " render " + args + " -o " + png);
    EXPECT_EQ(r.status, 0) << r.out;
    return read_png_rgba8(png);
}

// The bound for "the same pixels": the viewer blits the renderer's target to an 8-bit UNORM
// swapchain image, `voltex render` rounds the same target to 8 bits on the CPU. Vulkan lets a
// blit's float-to-UNORM conversion round either way, so one level of difference is allowed
// (and PSNR >= 50 dB); on lavapipe the two are identical.
void expect_same_pixels(const std::string& what, const Rgba8Image& viewer, const Rgba8Image& rendered) {
    ASSERT_EQ(viewer.width, rendered.width) << what;
    ASSERT_EQ(viewer.height, rendered.height) << what;
    ImageDiff d = compare_images(viewer, rendered);
    std::cout << what << ": max |diff| " << d.max_abs << ", PSNR " << d.psnr << " dB\n";
    EXPECT_LE(d.max_abs, 1.0) << what;
    EXPECT_GE(d.psnr, 50.0) << what;
    if (d.max_abs > 1.0)
        write_png_rgba8(out_path(what + "_diff.png"), diff_image(viewer, rendered, 16));
}

void expect_different(const std::string& what, const Rgba8Image& a, const Rgba8Image& b) {
    ImageDiff d = compare_images(a, b);
    EXPECT_LT(d.psnr, 40.0) << what << ": the pictures should differ";
}

const std::string kCamera = "--azimuth 40 --elevation 25 --zoom 1.2";
const std::string kSmall = "--width 256 --height 256";

// --- a scene for the encoder tests ------------------------------------------------------------

// Noise does not hit the BC3 encoder's fast paths for flat blocks, so an encode takes long
// enough to be cancelled half way.
Volume noise_volume(uint32_t n) {
    Volume v;
    v.dims = {n, n, n};
    std::vector<uint16_t> samples(v.voxel_count());
    uint32_t state = 12345;
    for (uint16_t& x : samples) {
        state = state * 1664525u + 1013904223u;
        x = uint16_t(state >> 20);  // 0 .. 4095
    }
    v.samples = std::move(samples);
    v.source = "noise";
    return v;
}

std::string tf_file(const std::string& name, const TransferFunction& tf) {
    std::string path = out_path(name + ".json");
    std::ofstream(path) << transfer_function_to_json(tf);
    return path;
}

}  // namespace

// --- no window needed ---------------------------------------------------------------------------

TEST(ViewerScript, ParsesCommandsAndRejectsMistakesUpFront) {
    Script s = parse_script("# a comment\ncamera 30 20\n\ncamera 30 20 1.5  # zoom too\n"
                            "drag left 10 10 50 60 5\nkey e\nresize 320 200\nscreenshot /tmp/x.png\nquit\n",
                            "t.script");
    ASSERT_EQ(s.commands.size(), 7u);
    EXPECT_EQ(s.commands[1].args.size(), 3u);
    EXPECT_EQ(s.commands[1].line, 4);
    EXPECT_EQ(s.commands[2].name, "drag");

    auto error_of = [](const std::string& text) {
        try {
            parse_script(text, "t.script");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error_of("quit\nfrobnicate 3\n").find("t.script:2: unknown command 'frobnicate'"), std::string::npos);
    EXPECT_NE(error_of("camera 30\n").find("expected 2 to 3 arguments"), std::string::npos);
    EXPECT_NE(error_of("camera 30 north\n").find("'north' is not a number"), std::string::npos);
    EXPECT_NE(error_of("resize 320 -2\n").find("not a whole number"), std::string::npos);
    EXPECT_NE(error_of("key ctrl-alt-del\n").find("unknown key"), std::string::npos);
    EXPECT_NE(error_of("framebuffer rgba64\n").find("rgba8, rgba16f or rgba32f"), std::string::npos);
    EXPECT_NE(error_of("drag up 0 0 1 1\n").find("left, right, middle or shift-left"), std::string::npos);
    EXPECT_TRUE(is_script_key("e"));
    EXPECT_TRUE(is_script_key("plus"));
    EXPECT_FALSE(is_script_key("E"));
}

TEST(ViewerTfEdit, PointsStaySortedAndOneOfEachKindRemains) {
    TransferFunction tf = load_transfer_function("grayscale");  // opacity at 0, 0.1, 1
    EXPECT_EQ(set_opacity_point(tf, 0.5f, 0.2f), 2u);
    EXPECT_EQ(tf.opacity.size(), 4u);
    EXPECT_EQ(set_opacity_point(tf, 0.5f, 0.7f), 2u);  // same x: set, not added
    EXPECT_EQ(tf.opacity[2][1], 0.7f);
    move_opacity_point(tf, 2, 5.0f, 2.0f);  // clamped between neighbours and to [0, 1]
    EXPECT_EQ(tf.opacity[2][0], 1.0f);
    EXPECT_EQ(tf.opacity[2][1], 1.0f);
    while (tf.opacity.size() > 1) ASSERT_TRUE(remove_opacity_point(tf, 0));
    EXPECT_FALSE(remove_opacity_point(tf, 0));
    EXPECT_FALSE(remove_color_point(tf, 5));
    set_color_point(tf, 0.25f, {1, 0, 0});
    EXPECT_EQ(tf.color.size(), 3u);
    EXPECT_EQ(tf.color[1][0], 0.25f);
    // Whatever was done, the TF is one the parser accepts.
    EXPECT_NO_THROW(parse_transfer_function(transfer_function_to_json(tf), "edited"));
}

TEST(ViewerTfEdit, WindowLevelMovesAndStretchesEveryPoint) {
    TransferFunction tf = load_transfer_function("ct-bone");  // points from -1000 to 2000 HU
    TfWindow wl = tf_window(tf);
    EXPECT_FLOAT_EQ(wl.level, 500);
    EXPECT_FLOAT_EQ(wl.width, 3000);
    const float x = tf.opacity[3][0];
    set_tf_window(tf, {700, 1500});
    EXPECT_FLOAT_EQ(tf.opacity.front()[0], -50);
    EXPECT_FLOAT_EQ(tf.opacity.back()[0], 1450);
    EXPECT_FLOAT_EQ(tf.opacity[3][0], 700 + (x - 500) / 2);
    TfAxis axis{{-1000, 3000}, TransferFunction::Space::Normalized};
    EXPECT_FLOAT_EQ(axis.to_data(0.25f), 0);
    EXPECT_FLOAT_EQ(axis.to_tf(1000), 0.5f);
}

TEST(ViewerCamera, ArcballOrbitZoomPanAndReset) {
    CameraController c;
    c.home.elevation_deg = 0;
    c.home.azimuth_deg = 30;
    c.params = c.home;
    auto cam = [&] { return make_orbit_camera(c.params, glm::dvec3(0), 1, 400, 400); };
    // Sideways from the centre, level camera: a turn about world z only.
    begin_drag(c, drag_mode_for(GLFW_MOUSE_BUTTON_LEFT, false), 200, 200);
    EXPECT_TRUE(drag_to(c, 240, 200, cam(), 1));
    end_drag(c);
    EXPECT_LT(c.params.azimuth_deg, 30);  // the scene follows the mouse, the eye goes the other way
    EXPECT_NEAR(c.params.elevation_deg, 0, 1e-9);
    // Up from the centre: the eye rises, the azimuth stays.
    const double az = c.params.azimuth_deg;
    begin_drag(c, DragMode::Orbit, 200, 200);
    EXPECT_TRUE(drag_to(c, 200, 260, cam(), 1));
    EXPECT_NEAR(c.params.azimuth_deg, az, 1e-9);
    EXPECT_GT(c.params.elevation_deg, 10);
    end_drag(c);
    // Zoom: dragging up zooms in; the wheel too.
    begin_drag(c, drag_mode_for(GLFW_MOUSE_BUTTON_RIGHT, false), 0, 100);
    drag_to(c, 0, 50, cam(), 1);
    EXPECT_GT(c.params.zoom, 1.2);
    const double z = c.params.zoom;
    EXPECT_TRUE(scroll_zoom(c, 1));
    EXPECT_NEAR(c.params.zoom, z * 1.1, 1e-12);
    // Pan with shift+left: the orbit centre moves against the mouse, in the view plane.
    begin_drag(c, drag_mode_for(GLFW_MOUSE_BUTTON_LEFT, true), 0, 0);
    Camera before = cam();
    drag_to(c, 10, 0, before, 1);
    EXPECT_LT(glm::dot(c.params.pan, before.right), 0);
    EXPECT_NEAR(glm::dot(c.params.pan, before.forward), 0, 1e-12);
    reset_view(c);
    EXPECT_EQ(c.params.zoom, 1);
    EXPECT_EQ(c.params.pan, glm::dvec3(0));
    EXPECT_EQ(c.mode, DragMode::None);
}

// The background encoder makes the textures prepare_volume makes for `voltex render` with the
// same TF: one function (make_textures) behind both, run on the encoder's thread.
// Drafts at 4x the spacing take a quarter of the steps a slice (at least one), so their
// slices lie no further apart than the full frame's and the occupancy boxes cover their slabs.
TEST(ViewerDrafts, CoarseStepsKeepTheSlicesOfTheView) {
    EXPECT_EQ(steps_for_spacing(4, 0.5, 0.5), 4u);   // the view itself
    EXPECT_EQ(steps_for_spacing(4, 0.5, 2.0), 1u);   // default draft: slices 2 voxels apart, as the view's
    EXPECT_EQ(steps_for_spacing(8, 0.25, 1.0), 2u);
    EXPECT_EQ(steps_for_spacing(3, 0.5, 2.0), 1u);   // never 0
    EXPECT_EQ(steps_for_spacing(16, 1.0, 3.0), 5u);  // 5 steps of 3: 15 <= 16
    EXPECT_EQ(steps_for_spacing(4, 2.0, 1.0), 4u);   // finer than the view: as the view
    for (uint32_t steps : {1u, 2u, 4u, 7u, 16u})
        for (double view : {0.125, 0.5, 1.0, 3.0})
            for (double factor : {1.0, 1.5, 4.0, 9.0}) {
                const uint32_t n = steps_for_spacing(steps, view, view * factor);
                EXPECT_GE(n, 1u);
                if (n > 1) {
                    EXPECT_LE(n * view * factor, steps * view * (1 + 1e-9)) << steps << " " << view << " " << factor;
                }
            }
}

TEST(ViewerEncoder, BackgroundEncodeEqualsPrepareVolume) {
    WorkerPool pool(2), encoder_pool(2);
    VolumeSpec spec;
    spec.rescale_slope = 2;
    spec.rescale_intercept = -100;
    spec.bricking.division = {1, 1, 2};
    spec.encoding = Encoding::Bc3;
    Volume vol = make_shepp_logan_3d(48);
    vol.source = "shepp-logan";
    TransferFunction tf = load_transfer_function("mri-brain");
    set_opacity_point(tf, 0.5f, 0.6f);
    spec.tf = tf_file("encoder_tf", tf);
    PreparedVolume expected = prepare_volume(spec, vol, RenderSpec{}, pool);
    // The volume as first shown, with another TF: the encode must arrive at `expected`.
    VolumeSpec first = spec;
    first.tf = "grayscale";
    PreparedVolume shown = prepare_volume(first, vol, RenderSpec{}, pool);
    BackgroundEncoder encoder({&shown}, PrepareOptions{}, encoder_pool, {});
    encoder.submit({0, {Encoding::Bc3, spec.quality, parse_transfer_function(transfer_function_to_json(tf), "tf")}});
    std::vector<EncodeResult> done;
    auto t0 = std::chrono::steady_clock::now();
    while (done.empty()) {
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
        done = encoder.take_finished();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const VolumeTextures& got = done[0].textures;
    ASSERT_EQ(got.bricks.size(), expected.textures.bricks.size());
    ASSERT_EQ(got.plan.size(), expected.textures.plan.size());
    for (std::size_t k = 0; k < got.bricks.size(); ++k) {
        EXPECT_EQ(got.bricks[k].texture.bytes, expected.textures.bricks[k].texture.bytes) << "brick " << k;
        EXPECT_EQ(got.bricks[k].box.unit_to_world, expected.textures.bricks[k].box.unit_to_world) << "brick " << k;
    }
}

TEST(ViewerEncoder, NewerRequestCancelsTheEncodeInProgress) {
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.encoding = Encoding::Bc3;
    PreparedVolume v = prepare_volume(spec, noise_volume(128), RenderSpec{}, pool);
    TransferFunction opaque = load_transfer_function("grayscale");
    set_opacity_point(opaque, 0.0f, 0.5f);  // nothing empty: every brick is encoded
    BackgroundEncoder encoder({&v}, PrepareOptions{}, pool, {});
    encoder.submit({0, {Encoding::Bc3, Bc3Quality::Best, opaque}});
    auto t0 = std::chrono::steady_clock::now();
    while (encoder.status().stage != "encoding") {
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    TransferFunction newer = opaque;
    set_opacity_point(newer, 1.0f, 0.9f);
    encoder.submit({0, {Encoding::Rgba8, Bc3Quality::Best, newer}});
    std::vector<EncodeResult> results;
    while (encoder.status().busy) {
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120));
        for (auto& r : encoder.take_finished()) results.push_back(std::move(r));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (auto& r : encoder.take_finished()) results.push_back(std::move(r));
    ASSERT_EQ(results.size(), 1u);  // only the newest request's result
    EXPECT_EQ(results[0].textures.encoding, Encoding::Rgba8);
    EXPECT_EQ(results[0].textures.tf.opacity, newer.opacity);
    EXPECT_EQ(encoder.status().cancelled, 1u);
}

// A viewer scene without a window: texture bytes per encoding are the bytes of the images it
// holds (what the ledger records for volume textures).
TEST(ViewerScene, TextureBytesPerEncodingAreTheImagesHeld) {
    auto ctx = make_context();
    WorkerPool pool(2);
    Scene scene = default_scene();
    scene.volumes.push_back(scene.volumes[0]);
    scene.volumes[0].encoding = Encoding::Bc3;
    scene.volumes[1].encoding = Encoding::Bc4;
    scene.volumes[1].translate = {300, 0, 0};
    ViewerScene s = load_viewer_scene(*ctx, scene, pool);
    auto bytes = texture_bytes_by_encoding(s);
    ASSERT_EQ(bytes.size(), 2u);
    EXPECT_EQ(bytes[Encoding::Bc3] + bytes[Encoding::Bc4], ctx->ledger().total(MemoryKind::VolumeTexture));
    EXPECT_GT(bytes[Encoding::Bc3], bytes[Encoding::Bc4]);  // 1 byte a voxel against 0.5
    expect_no_validation_messages(*ctx);
}

// Issue 14's background uploads, and issue 13's "a cancelled prepare leaves no device
// allocation behind": an upload superseded before it is swapped in frees everything it made
// (images and staging), and one swapped in frees the textures it replaces.
TEST(ViewerScene, SupersededUploadLeavesNoDeviceAllocation) {
    auto ctx = make_context();
    WorkerPool pool(2);
    Scene scene = default_scene();
    scene.volumes[0].encoding = Encoding::Bc4;
    ViewerScene s = load_viewer_scene(*ctx, scene, pool);
    const MemoryLedger& ledger = ctx->ledger();
    const uint64_t textures = ledger.total(MemoryKind::VolumeTexture), staging = ledger.total(MemoryKind::Staging);
    Scene as_r8 = scene;
    as_r8.volumes[0].encoding = Encoding::R8;
    const PreparedScene encoded = prepare_scene(as_r8, pool, {4096, true});
    VolumeTextures first = encoded.volumes[0].textures, second = first;
    {
        std::optional<PendingVolumeUpload> up = start_volume_upload(*ctx, s, 0, first);
        ASSERT_TRUE(up.has_value());
        EXPECT_GT(ledger.total(MemoryKind::VolumeTexture), textures);  // both copies, for now
        EXPECT_GT(ledger.total(MemoryKind::Staging), staging);
    }  // superseded: dropped before it was swapped in
    EXPECT_EQ(ledger.total(MemoryKind::VolumeTexture), textures);
    EXPECT_EQ(ledger.total(MemoryKind::Staging), staging);
    std::optional<PendingVolumeUpload> up = start_volume_upload(*ctx, s, 0, second);
    ASSERT_TRUE(up.has_value());
    const auto t0 = std::chrono::steady_clock::now();
    while (!up->done()) {
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    finish_volume_upload(*ctx, s, std::move(*up));
    up.reset();
    EXPECT_EQ(s.prepared.volumes[0].textures.encoding, Encoding::R8);
    uint64_t held = 0;
    for (const GpuImage& img : s.gpu.volumes[0].images) held += img.bytes;
    EXPECT_EQ(ledger.total(MemoryKind::VolumeTexture), held);  // the bc4 images are gone
    EXPECT_GT(held, textures);                                 // r8 takes twice bc4's bytes
    EXPECT_EQ(ledger.total(MemoryKind::Staging), staging);
    expect_no_validation_messages(*ctx);
}

// --- the viewer under Xvfb ----------------------------------------------------------------------

// A scripted camera, a mouse drag (drawn coarsely while it moves), and the +, F and E keys,
// each screenshot compared with `voltex render` of the same camera and settings.
TEST(ViewerXvfb, ScreenshotsMatchVoltexRender) {
    VOLTEX_REQUIRE_DISPLAY();
    CommandRun r = view("match", kSmall,
                 "camera 40 25 1.2\nui off\nscreenshot " + out_path("match_a.png") +
                     "\n"
                     "drag left 128 128 170 100 4\nprint-state\nwait-full\nprint-state\nprint-camera\nscreenshot " +
                     out_path("match_b.png") +
                     "\n"
                     "key plus\nkey f\nscreenshot " + out_path("match_c.png") +
                     "\nprint-state\n"
                     // E moves every volume to the next encoding.
                     "key e\nwait-encode\nscreenshot " + out_path("match_d.png") + "\nprint-state\nquit\n");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("camera: (--azimuth \\S+ --elevation \\S+ --zoom \\S+)")))
        << r.out;
    const std::string dragged = m[1];
    // F and E moved to the next target precision and encoding; which ones depends on what
    // auto chose on this device, so the states say.
    std::vector<std::pair<std::string, std::string>> states;
    const std::regex state("spacing drawn 1, .*framebuffer (\\S+), encoding (\\S+)");
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), state); it != std::sregex_iterator(); ++it)
        states.push_back({(*it)[1], (*it)[2]});
    ASSERT_EQ(states.size(), 2u) << r.out;
    const std::string after_f = states[0].first, after_e = states[1].second;
    EXPECT_NE(states[0].second, after_e) << "E changed no encoding";
    // While the camera moved it was drawn as drafts at 4x the spacing; once still, refined to
    // the chosen one.
    EXPECT_NE(r.out.find("state: interactive yes, spacing drawn 2, draft "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("state: interactive no, spacing drawn 0.5, full 256x256,"), std::string::npos) << r.out;
    Rgba8Image a = read_png_rgba8(out_path("match_a.png")), b = read_png_rgba8(out_path("match_b.png"));
    expect_same_pixels("scripted camera", a, render("match_a", kSmall + " " + kCamera));
    expect_same_pixels("after a drag", b, render("match_b", kSmall + " " + dragged));
    expect_different("the drag turned the camera", a, b);
    expect_same_pixels("spacing 1, " + after_f, read_png_rgba8(out_path("match_c.png")),
                       render("match_c", kSmall + " " + dragged + " --spacing 1 --framebuffer " + after_f));
    expect_same_pixels(after_e + " textures", read_png_rgba8(out_path("match_d.png")),
                       render("match_d", kSmall + " " + dragged + " --spacing 1 --framebuffer " + after_f +
                                             " --encoding " + after_e));
}

// The swapchain is recreated for each size; minimised, the viewer waits and draws nothing;
// afterwards it still draws what `voltex render` draws at that size.
TEST(ViewerXvfb, SurvivesResizeAndMinimise) {
    VOLTEX_REQUIRE_DISPLAY();
    view("resize", kSmall,
         "camera 40 25 1.2\nresize 320 200\nwait 0.2\nui off\nscreenshot " + out_path("resize_a.png") +
             "\n"
             "ui on\nminimise\nwait 0.3\nrestore\nresize 200 300\nresize 256 256\nui off\nscreenshot " +
             out_path("resize_b.png") + "\nquit\n");
    expect_same_pixels("resized to 320x200", read_png_rgba8(out_path("resize_a.png")),
                       render("resize_a", "--width 320 --height 200 " + kCamera));
    expect_same_pixels("after minimise and restore", read_png_rgba8(out_path("resize_b.png")),
                       render("resize_b", kSmall + " " + kCamera));
}

// A preset change and point edits re-encode in the background; each result differs from the
// picture before and equals `voltex render --tf` of the same TF.
TEST(ViewerXvfb, ScriptedTfEditsMatchRenderWithTheSameTf) {
    VOLTEX_REQUIRE_DISPLAY();
    const std::string edited_tf = out_path("tf_edited.json");
    view("tf", kSmall,
         "camera 40 25 1.2\nui off\nscreenshot " + out_path("tf_a.png") +
             "\n"
             "tf ct-soft-tissue\nwait-encode\nscreenshot " + out_path("tf_b.png") +
             "\n"
             "opacity 300 0.9\ncolor 300 1 0 0\nopacity 100 0.5\nwait-encode\nsave-tf " + edited_tf +
             "\nscreenshot " + out_path("tf_c.png") + "\nquit\n");
    Rgba8Image a = read_png_rgba8(out_path("tf_a.png")), b = read_png_rgba8(out_path("tf_b.png")),
               c = read_png_rgba8(out_path("tf_c.png"));
    expect_different("preset change", a, b);
    expect_different("point edits", b, c);
    expect_same_pixels("preset ct-soft-tissue", b, render("tf_b", kSmall + " " + kCamera + " --tf ct-soft-tissue"));
    expect_same_pixels("edited TF", c, render("tf_c", kSmall + " " + kCamera + " --tf " + edited_tf));
}

// C cuts the volume with a plane through the scene's centre facing the camera (issue 14,
// item 2): the picture is what `voltex render --clip-plane` gives for that plane, and it turns
// with the camera.
TEST(ViewerXvfb, CutPlaneMatchesRenderWithTheSameClipPlane) {
    VOLTEX_REQUIRE_DISPLAY();
    CommandRun r = view("cut", kSmall,
                        "camera 40 25 1.2\nui off\nscreenshot " + out_path("cut_a.png") + "\nkey c\nprint-state\nscreenshot " +
                            out_path("cut_b.png") + "\nkey k\nprint-state\nscreenshot " + out_path("cut_c.png") +
                            "\nquit\n");
    EXPECT_NE(r.out.find(", cut on"), std::string::npos) << r.out;
    // The plane the viewer used: the default scene's centre and the scripted camera's direction.
    WorkerPool pool(1);
    const PreparedScene s = prepare_scene(default_scene(), pool, {4096, true});
    CameraParams p = s.scene.camera;
    p.azimuth_deg = 40, p.elevation_deg = 25, p.zoom = 1.2;
    const Camera cam = make_orbit_camera(p, s.centre, s.radius, 256, 256);
    char plane[256];
    std::snprintf(plane, sizeof plane, "%.17g,%.17g,%.17g,%.17g", cam.forward.x, cam.forward.y, cam.forward.z,
                  -glm::dot(cam.forward, s.centre));
    const Rgba8Image whole = read_png_rgba8(out_path("cut_a.png")), cut = read_png_rgba8(out_path("cut_b.png"));
    expect_different("the cut", whole, cut);
    expect_same_pixels("cut plane", cut, render("cut_b", kSmall + " " + kCamera + " --clip-plane " + plane));
    // K caps the cut with the section there (issue 14, item 3: the section in the 3D view).
    EXPECT_NE(r.out.find(", cut on, caps on"), std::string::npos) << r.out;
    const Rgba8Image capped = read_png_rgba8(out_path("cut_c.png"));
    expect_different("the cap", cut, capped);
    expect_same_pixels("capped cut", capped,
                       render("cut_c", kSmall + " " + kCamera + " --clip-plane " + plane + " --caps on"));
}

// Issue 14, item 1: the viewer never waits for a long frame. A full frame at a fine spacing
// (thousands of slices) is being rendered when a mouse drag starts; the drag's events are
// served by drafts (reduced resolution, coarse spacing) that start no later than the draft
// in progress ends, the long frame gives way between its parts, and once the drag stops
// the refinement ends at the full picture `voltex render` gives for the final camera.
TEST(ViewerXvfb, InputDuringALongFrameTakesOverWithinADraft) {
    VOLTEX_REQUIRE_DISPLAY();
    const std::string stats = out_path("long_frame.json");
    CommandRun r = view("long", kSmall + " " + kCamera + " --stats " + stats,
                        "ui off\nspacing 0.05\nwait-rendering full\norbit 60 0.6\nwait-full\nprint-camera\n"
                        "print-state\nscreenshot " + out_path("long_final.png") + "\nquit\n");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex("camera: (--azimuth \\S+ --elevation \\S+ --zoom \\S+)")))
        << r.out;
    const std::string camera = m[1];
    EXPECT_NE(r.out.find("spacing drawn 0.05, full 256x256"), std::string::npos) << r.out;
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(stats));
    const nlohmann::json& sum = j["summary"];
    std::cout << "viewer stats: " << sum.dump() << "\n";

    // The full frame that was running when the drag began stopped with parts left.
    bool full_gave_way = false;
    for (const auto& c : j["cancelled"])
        if (c["quality"] == "full" && c["parts_left"].get<int>() > 0) full_gave_way = true;
    EXPECT_TRUE(full_gave_way) << j["cancelled"].dump();
    // Every event of the drag began its render within one draft frame (FrameLog's rule,
    // kWaitSlackMs beyond it), and the drag was shown as drafts, coarser than the full frame.
    ASSERT_GT(sum["events"].get<int>(), 10);
    EXPECT_EQ(sum["events_waiting_over_one_draft"].get<int>(), 0) << j["events"].dump();
    EXPECT_GE(sum["drafts"].get<int>(), 2);
    for (const auto& e : j["events"]) EXPECT_TRUE(e.contains("delay_ms")) << "never shown: " << e.dump();
    double longest_draft = 0;
    for (const auto& rd : j["renders"])
        if (rd["quality"] == "draft") {
            EXPECT_GE(rd["spacing"].get<double>(), 1.0);
            EXPECT_LE(rd["width"].get<int>(), 256);
            longest_draft = std::max(longest_draft, rd["ms"].get<double>());
        }
    // A draft costs a fraction of the full frame (here ~20x fewer slices).
    EXPECT_LT(longest_draft, sum["full_median_ms"].get<double>() / 2);
    // Refinement ended at the full quality of the final view, and it is `voltex render`'s picture.
    const nlohmann::json& last = j["renders"].back();
    EXPECT_EQ(last["quality"], "full");
    EXPECT_EQ(last["serial"], j["events"].back()["serial"]);
    expect_same_pixels("final full frame", read_png_rgba8(out_path("long_final.png")),
                       render("long_final", kSmall + " " + camera + " --spacing 0.05"));
}

// Issue 14, item 2 in the viewer: dragging faces of the crop box (the UI's range sliders,
// scripted a voxel at a time) changes the picture as `--crop` does. The viewer cuts the
// draw boxes and keeps its textures, where --crop encodes only the box (r16 on both sides,
// so no encoder error differs). They differ where the cut faces show: there the last half
// voxel filters with the voxels beyond the face (the bright bone of the skull's cut rim,
// up to 96/255), and the slices are anchored at the whole scene's centre, not the crop's.
// Measured 37.3 dB; bound 34 dB, while the crop changes the picture by far more (22.4 dB
// against the uncropped one; bound 25).
TEST(ViewerXvfb, CropFaceDragMatchesTheCliCrop) {
    VOLTEX_REQUIRE_DISPLAY();
    CommandRun r = view("crop", kSmall + " " + kCamera + " --encoding r16",
                        "ui off\nscreenshot " + out_path("crop_whole.png") +
                            "\ncrop-face x hi 80 0.4\ncrop-face z lo 30 0.3\nprint-state\nscreenshot " +
                            out_path("crop.png") + "\nquit\n");
    WorkerPool pool(2);
    auto ctx = make_context();
    Scene whole_scene = default_scene();
    const PreparedScene whole = prepare_scene(whole_scene, pool, {4096, true});
    const auto dims = whole.volumes[0].dims;
    Scene crop_scene = default_scene();
    crop_scene.volumes[0].encoding = Encoding::R16;
    crop_scene.volumes[0].crop = CropBox{{0, 0, 30}, {80, dims[1], dims[2]}};
    crop_scene.render.width = crop_scene.render.height = 256;
    PreparedScene cropped = prepare_scene(crop_scene, pool, {4096, true});
    // The same camera: the viewer orbits the whole volume's centre at its radius.
    cropped.scene.camera.azimuth_deg = 40, cropped.scene.camera.elevation_deg = 25;
    cropped.scene.camera.zoom = 1.2 * cropped.radius / whole.radius;
    cropped.scene.camera.pan = whole.centre - cropped.centre;
    const HeadlessResult cli = render_headless(*ctx, cropped, pool);
    write_png_rgba8(out_path("crop_cli.png"), cli.picture);
    const Rgba8Image shown = read_png_rgba8(out_path("crop.png"));
    const ImageDiff d = compare_images(shown, cli.picture);
    const ImageDiff far = compare_images(shown, read_png_rgba8(out_path("crop_whole.png")));
    std::cout << "viewer crop against --crop: PSNR " << d.psnr << " dB, max |diff| " << d.max_abs
              << "; against the uncropped picture " << far.psnr << " dB\n";
    EXPECT_GE(d.psnr, 34.0);
    EXPECT_LT(far.psnr, 25.0);
    expect_no_validation_messages(*ctx);
}

namespace {

// The square of `side` pixels at (at, at) of a screenshot: where the section pane is drawn.
Rgba8Image square_at(const Rgba8Image& img, uint32_t at, uint32_t side) {
    Rgba8Image out;
    out.width = out.height = side;
    for (uint32_t y = 0; y < side; ++y)
        for (uint32_t x = 0; x < side; ++x)
            for (int c = 0; c < 4; ++c) out.rgba.push_back(img.rgba[(std::size_t(at + y) * img.width + at + x) * 4 + c]);
    return out;
}

}  // namespace

// Issue 14, item 3 in the viewer: the section pane (P) shows the axial section through the
// scene's centre in its corner, from the 3D view's textures, and it is the picture
// `voltex render --section axial` gives at the pane's size (its camera aimed straight at the
// section, the scene's zoom kept); the 3D view around it is unchanged.
TEST(ViewerXvfb, SectionPaneMatchesRenderSection) {
    VOLTEX_REQUIRE_DISPLAY();
    view("pane", kSmall + " " + kCamera + " --encoding bc4",
         "ui off\nscreenshot " + out_path("pane_off.png") + "\nkey p\nkey p\nkey p\nscreenshot " +
             out_path("pane_axial.png") + "\nquit\n");
    const uint32_t side = 256 / 3, at = 256 - side - 8;  // ViewerApp::pane_rect
    const Rgba8Image shown = read_png_rgba8(out_path("pane_axial.png")), off = read_png_rgba8(out_path("pane_off.png"));
    const Rgba8Image pane = square_at(shown, at, side);
    expect_same_pixels("axial pane", pane,
                       render("pane_axial", "--width " + std::to_string(side) + " --height " + std::to_string(side) +
                                                " --zoom 1.2 --encoding bc4 --section axial"));
    // With a grayscale window the pane is render --section's with that window too.
    view("pane_window", kSmall + " " + kCamera + " --encoding bc4 --window 300,1500",
         "ui off\npane coronal\nscreenshot " + out_path("pane_coronal.png") + "\nquit\n");
    expect_same_pixels("coronal pane, window 300,1500", square_at(read_png_rgba8(out_path("pane_coronal.png")), at, side),
                       render("pane_coronal", "--width " + std::to_string(side) + " --height " + std::to_string(side) +
                                                  " --zoom 1.2 --encoding bc4 --section coronal --window 300,1500"));
    // Outside the pane, the 3D view as before.
    Rgba8Image outside = shown, outside_off = off;
    for (uint32_t y = at; y < at + side; ++y)
        for (uint32_t x = at; x < at + side; ++x)
            for (int c = 0; c < 4; ++c)
                outside.rgba[(std::size_t(y) * 256 + x) * 4 + c] = outside_off.rgba[(std::size_t(y) * 256 + x) * 4 + c] = 0;
    expect_same_pixels("3D view beside the pane", outside, outside_off);
    expect_different("the pane shows something", pane, square_at(off, at, side));
}

// With the UI drawn (ImGui's Vulkan backend, the help overlay), keys that re-encode, and
// --frames: still no validation message, exit status 0, and the frame time is reported.
TEST(ViewerXvfb, ExitsCleanlyWithTheUiUnderValidation) {
    VOLTEX_REQUIRE_DISPLAY();
    CommandRun r = view("ui", kSmall + " --frames 3",
                 "help on\nkey t\nkey e\nwait-encode\nscreenshot " + out_path("ui.png") + "\nhelp off\nkey q\n");
    EXPECT_NE(r.out.find("median"), std::string::npos) << r.out;
    Rgba8Image ui = read_png_rgba8(out_path("ui.png"));
    EXPECT_EQ(ui.width, 256u);
    // A bad script is refused before the window opens, with one line naming it.
    const std::string bad = out_path("bad.script");
    std::ofstream(bad) << "camera 1 2\nfly away\n";
    CommandRun b = run_command(*display_prefix() + VOLTEX_CLI + " view " + kSmall + " --script " + bad);
    EXPECT_NE(b.status, 0);
    EXPECT_NE(b.out.find("bad.script:2: unknown command 'fly'"), std::string::npos) << b.out;
}

// Placement from the file (issue 14, item 4): volumes where their headers put them, in one
// patient space (LPS, mm), and what crop and resampling do to that frame.
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "scene/scene.h"
#include "scene/scene_reference.h"
#include "scene_support.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "volume/phantoms.h"
#include "volume/resample.h"

using namespace voltex;
using namespace voltex::test;

namespace {

double max_abs_diff(const glm::dmat4& a, const glm::dmat4& b) {
    double m = 0;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
    return m;
}

glm::dvec3 corner(const glm::dmat4& unit_to_world, glm::dvec3 u) { return glm::dvec3(unit_to_world * glm::dvec4(u, 1.0)); }

// An oblique frame: 25 degrees about (1, 2, 0.5), spacing 1.2, 0.9, 1.5, shifted.
glm::dmat4 oblique_frame() {
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(-40, 12, 75));
    m = glm::rotate(m, glm::radians(25.0), glm::normalize(glm::dvec3(1, 2, 0.5)));
    return glm::scale(m, glm::dvec3(1.2, 0.9, 1.5));
}

std::string phantom_tf() {
    return write_tf("phantom", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 0.9, 0.8]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
}

}  // namespace

TEST(Placement, ParsesAndResolves) {
    Scene s = parse_scene(R"({"placement": "file", "volumes": [{"path": "a.nii"}]})", "s.json", "");
    EXPECT_EQ(s.placement, Placement::File);
    EXPECT_EQ(parse_scene(R"({"volumes": [{"path": "a.nii"}]})", "s.json", "").placement, Placement::Auto);
    expect_error([] { parse_scene(R"({"placement": "header", "volumes": [{"path": "a"}]})", "s.json", ""); },
                 {"s.json", "placement"});
    // File placement of a volume without a world frame names the file.
    WorkerPool pool(1);
    VolumeSpec spec;
    spec.path = "plain.raw";
    spec.placement = Placement::File;
    Volume v = make_shepp_logan_3d(8);
    v.source = "plain.raw";
    expect_error([&] { prepare_volume(spec, std::move(v), RenderSpec{}, pool); }, {"plain.raw", "world frame"});
}

// A voxel's centre lands where the header says, and crop and resampling move the frame so the
// voxels stay where they were.
TEST(Placement, FileFrameSurvivesCropAndResampling) {
    WorkerPool pool(1);
    Volume v = make_shepp_logan_3d(20);
    v.index_to_patient = oblique_frame();
    VolumeSpec spec;
    spec.placement = Placement::File;
    spec.tf = phantom_tf();
    spec.encoding = Encoding::R8;
    const PreparedVolume whole = prepare_volume(spec, v, RenderSpec{}, pool);
    // The centre of voxel (3, 4, 5) is at unit ((3, 4, 5) + 0.5) / 20.
    const glm::dvec3 at = corner(whole.box.unit_to_world, (glm::dvec3(3, 4, 5) + 0.5) / 20.0);
    EXPECT_NEAR(glm::length(at - glm::dvec3(oblique_frame() * glm::dvec4(3, 4, 5, 1))), 0.0, 1e-9);

    // Cropped [4, 16) x [2, 20) x [0, 10): the box is the whole's sub-box.
    VolumeSpec cropped = spec;
    cropped.crop = CropBox{{4, 2, 0}, {16, 20, 10}};
    const PreparedVolume part = prepare_volume(cropped, v, RenderSpec{}, pool);
    const glm::dvec3 lo = corner(part.box.unit_to_world, glm::dvec3(0)), hi = corner(part.box.unit_to_world, glm::dvec3(1));
    EXPECT_NEAR(glm::length(lo - corner(whole.box.unit_to_world, glm::dvec3(4, 2, 0) / 20.0)), 0.0, 1e-9);
    EXPECT_NEAR(glm::length(hi - corner(whole.box.unit_to_world, glm::dvec3(16, 20, 10) / 20.0)), 0.0, 1e-9);

    // Resampled to 13 x 31 x 20: the same box in the world.
    VolumeSpec resampled = spec;
    resampled.resample = std::array<uint32_t, 3>{13, 31, 20};
    const PreparedVolume r = prepare_volume(resampled, v, RenderSpec{}, pool);
    EXPECT_LT(max_abs_diff(r.box.unit_to_world, whole.box.unit_to_world), 1e-9);
    // And downsampled: voxel o's centre is the old 2o + 1/2.
    const Volume half = downsample2(v);
    ASSERT_TRUE(half.index_to_patient);
    const glm::dvec3 c0 = glm::dvec3(*half.index_to_patient * glm::dvec4(1, 2, 3, 1));
    EXPECT_NEAR(glm::length(c0 - glm::dvec3(oblique_frame() * glm::dvec4(2.5, 4.5, 6.5, 1))), 0.0, 1e-9);
}

// A volume overlays its resampled copy when each carries its own header: rendered alone, each
// against the CPU reference of the original. A copy placed one voxel off fails the same bound,
// so the bound sees misplacement.
TEST(Placement, ResampledCopyWithItsHeaderOverlaysTheOriginal) {
    auto ctx = make_context();
    WorkerPool pool(2);
    Volume v = make_shepp_logan_3d(40);
    v.index_to_patient = oblique_frame();
    VolumeSpec spec;
    spec.placement = Placement::File;
    spec.tf = phantom_tf();
    spec.encoding = Encoding::R16;
    RenderSpec r;
    r.width = r.height = 96;
    r.spacing = 0.5;
    CameraParams cam;
    cam.azimuth_deg = 30;
    cam.elevation_deg = 20;
    const PreparedScene original = scene_of(spec, v, cam, r, pool);
    const auto gpu_original = render_headless(*ctx, original, pool);
    const ReferenceImage truth = render_scene_reference(original, gpu_original.camera, 0.1, pool);
    std::vector<float> tf(truth.rgb.begin(), truth.rgb.end());

    Volume copy = resample_trilinear(v, {56, 56, 56});  // frame moved with it
    Volume off = copy;
    off.index_to_patient = *copy.index_to_patient * glm::translate(glm::dmat4(1.0), glm::dvec3(1, 0, 0));
    auto psnr_of = [&](const Volume& vol) {
        PreparedScene s = scene_of(spec, vol, cam, r, pool);
        s.centre = original.centre, s.radius = original.radius;  // the same camera as the original's
        const auto res = render_headless(*ctx, s, pool);
        return compare_images(rgb_from_rgba8(res.picture), tf, 96, 96).psnr;
    };
    const double placed = psnr_of(copy), misplaced = psnr_of(off);
    const double own = compare_images(rgb_from_rgba8(gpu_original.picture), tf, 96, 96).psnr;
    std::cout << "against the original's reference: original " << own << " dB, resampled copy " << placed
              << " dB, copy one voxel off " << misplaced << " dB\n";
    EXPECT_GT(placed, 30.0);
    EXPECT_GT(placed, misplaced + 4.0);
    expect_no_validation_messages(*ctx);
}

// A NIfTI with a rotated sform renders rotated: file placement gives the box that centre
// placement gives with the same rotation and translation spelled out in the scene.
TEST(Placement, RotatedFrameRendersAsTheSameRotationSpelledOut) {
    auto ctx = make_context();
    WorkerPool pool(2);
    Volume v = make_shepp_logan_3d(32);
    const glm::dmat4 frame = oblique_frame();
    v.index_to_patient = frame;
    v.spacing = {1.2, 0.9, 1.5};  // as the frame's columns
    VolumeSpec file, spelled;
    file.placement = Placement::File;
    file.tf = spelled.tf = phantom_tf();
    file.encoding = spelled.encoding = Encoding::Bc4;
    spelled.placement = Placement::Centre;
    spelled.rotate_axis = glm::normalize(glm::dvec3(1, 2, 0.5));
    spelled.rotate_deg = 25;
    spelled.translate = glm::dvec3(frame * glm::dvec4(glm::dvec3(32 / 2.0 - 0.5), 1.0));  // the grid's centre
    RenderSpec r;
    r.width = r.height = 80;
    CameraParams cam;
    cam.azimuth_deg = 10;
    const PreparedScene a = scene_of(file, v, cam, r, pool), b = scene_of(spelled, v, cam, r, pool);
    EXPECT_LT(max_abs_diff(a.volumes[0].box.unit_to_world, b.volumes[0].box.unit_to_world), 1e-9);
    const auto ra = render_headless(*ctx, a, pool), rb = render_headless(*ctx, b, pool);
    EXPECT_EQ(ra.picture.rgba, rb.picture.rgba);
    // And not the unrotated render.
    VolumeSpec plain = spelled;
    plain.rotate_deg = 0;
    const auto rp = render_headless(*ctx, scene_of(plain, v, cam, r, pool), pool);
    EXPECT_NE(ra.picture.rgba, rp.picture.rgba);
    expect_no_validation_messages(*ctx);
}

// The T1 and T2 scans of one individual (../shared/data): the same oblique sform, so with
// file placement (auto picks it for two framed volumes) their boxes coincide exactly, tilted
// about 19 degrees against the patient axes; cropped halves tile the head.
TEST(Placement, StrokeT1AndT2OverlayByTheirHeaders) {
    const std::string t1 = shared_data("stroke_T1.nii.gz"), t2 = shared_data("stroke_T2.nii.gz");
    VOLTEX_REQUIRE(std::filesystem::exists(t1) && std::filesystem::exists(t2), "../shared/data stroke_T1/T2");
    WorkerPool pool(2);
    Scene scene = load_scene_file(source_dir() + "/assets/scenes/stroke_t1_t2.json");
    ASSERT_EQ(scene.placement, Placement::File);
    scene.placement = Placement::Auto;  // auto must pick file for two framed volumes
    for (auto& v : scene.volumes) v.crop.reset(), v.encoding = Encoding::R8;
    PreparedScene whole = prepare_scene(scene, pool, {4096, true});
    ASSERT_EQ(whole.volumes.size(), 2u);
    EXPECT_EQ(whole.volumes[0].spec.placement, Placement::File);
    const glm::dmat4& m1 = whole.volumes[0].box.unit_to_world;
    EXPECT_LT(max_abs_diff(m1, whole.volumes[1].box.unit_to_world), 1e-9) << "T1 and T2 do not coincide";
    // The grid's z axis against the patient's superior axis.
    const glm::dvec3 z = glm::normalize(glm::dvec3(m1 * glm::dvec4(0, 0, 1, 0)));
    const double tilt = std::acos(std::abs(z.z)) * 180.0 / 3.14159265358979323846;
    std::cout << "stroke T1/T2: grid z axis " << tilt << " degrees off the patient's superior axis\n";
    EXPECT_GT(tilt, 15.0);
    EXPECT_LT(tilt, 25.0);

    // The scene as written: T1's [0, 62) and T2's [62, 124) along x meet in one face.
    scene.volumes = load_scene_file(source_dir() + "/assets/scenes/stroke_t1_t2.json").volumes;
    for (auto& v : scene.volumes) v.encoding = Encoding::R8;
    PreparedScene halves = prepare_scene(scene, pool, {4096, true});
    const glm::dmat4 &a = halves.volumes[0].box.unit_to_world, &b = halves.volumes[1].box.unit_to_world;
    for (glm::dvec3 u : {glm::dvec3(0, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 1)})
        EXPECT_NEAR(glm::length(corner(a, u + glm::dvec3(1, 0, 0)) - corner(b, u)), 0.0, 1e-9);
    EXPECT_NEAR(glm::length(corner(a, glm::dvec3(0)) - corner(m1, glm::dvec3(0))), 0.0, 1e-9);
    EXPECT_NEAR(glm::length(corner(b, glm::dvec3(1)) - corner(m1, glm::dvec3(1))), 0.0, 1e-9);
}

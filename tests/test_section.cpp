// Section views (issue 14, item 3): the scalars on one plane, opaque, drawn from the same
// texture as the volume rendering, against the CPU reference's value where each ray meets
// the plane.
#include <iostream>

#include <gtest/gtest.h>

#include "scene/gpu_scene.h"
#include "scene/scene.h"
#include "scene/scene_reference.h"
#include "scene_support.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "volume/phantoms.h"

using namespace voltex;
using namespace voltex::test;

namespace {

struct SectionRun {
    ImageDiff diff;
    Rgba8Image picture;
};

SectionRun section_against_reference(VulkanContext& ctx, const SectionSpec& section, Encoding e,
                                     const std::optional<WindowLevel>& wl, const std::string& name) {
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = write_tf("phantom", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 0.9, 0.8]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
    spec.encoding = e;
    spec.bricking.division = {2, 1, 2};
    RenderSpec r;
    r.width = r.height = 96;
    r.section = section;
    r.window_level = wl;
    CameraParams cam;
    aim_at_section(section, cam);
    if (section.axis < 0) cam.azimuth_deg = 25, cam.elevation_deg = 20;
    const PreparedScene s = scene_of(spec, make_shepp_logan_3d(48), cam, r, pool);
    const HeadlessResult res = render_headless(ctx, s, pool);
    const ReferenceImage ref = render_scene_reference(s, res.camera, 0.1, pool);
    std::vector<float> rf(ref.rgb.begin(), ref.rgb.end());
    write_png_rgba8(output_dir() + "/" + name + ".png", res.picture);
    write_png_rgba8(output_dir() + "/" + name + "_reference.png", rgba8_from_rgb(rf, r.width, r.height));
    return {compare_images(rgb_from_rgba8(res.picture), rf, r.width, r.height), res.picture};
}

}  // namespace

TEST(Section, ParsesNamesAndPlanes) {
    EXPECT_EQ(parse_section("axial", "--section").axis, 2);
    EXPECT_EQ(parse_section("sagittal", "--section").axis, 0);
    const SectionSpec p = parse_section("0,3,4,10", "--section");
    EXPECT_EQ(p.axis, -1);
    EXPECT_NEAR(p.plane.y, 0.6, 1e-12);
    EXPECT_NEAR(p.plane.w, 2.0, 1e-12);
    expect_error([] { parse_section("transverse", "--section"); }, {"--section", "axial"});
    const ClipPlane c = section_plane(parse_section("coronal", "x"), glm::dvec3(1, 2, 3));
    EXPECT_DOUBLE_EQ(c.y, 1.0);
    EXPECT_DOUBLE_EQ(c.w, -2.0);
    CameraParams cam;
    aim_at_section(parse_section("axial", "x"), cam);
    EXPECT_TRUE(cam.orthographic);
    EXPECT_DOUBLE_EQ(cam.elevation_deg, 90.0);
}

// Axial, sagittal at an offset and an oblique plane seen in perspective, through the TF and
// through a window: against the reference's value at each ray's crossing. Bound 55 dB
// (measured 64.4, 70.2 and 71.4 on lavapipe); the same section an eighth of the volume
// further along gives another image.
TEST(Section, MatchesTheReferenceAtThePlane) {
    auto ctx = make_context();
    SectionSpec axial;
    axial.axis = 2;
    SectionSpec sagittal;
    sagittal.axis = 0;
    sagittal.offset = 5;
    SectionSpec oblique;
    oblique.plane = ClipPlane(glm::normalize(glm::dvec3(1, 0.5, 1)), 2.0);
    const WindowLevel wl{0.5, 0.8};
    for (const auto& [name, sec, e, w] :
         {std::tuple{"axial_tf", axial, Encoding::Bc4, std::optional<WindowLevel>{}},
          std::tuple{"sagittal_window", sagittal, Encoding::R16, std::optional<WindowLevel>{wl}},
          std::tuple{"oblique_window", oblique, Encoding::R8, std::optional<WindowLevel>{wl}}}) {
        SCOPED_TRACE(name);
        const SectionRun run = section_against_reference(*ctx, sec, e, w, name);
        std::cout << name << ": PSNR " << run.diff.psnr << " dB, max " << run.diff.max_abs << "\n";
        EXPECT_GT(run.diff.psnr, 55.0);
    }
    SectionSpec moved = axial;
    moved.offset = 6;  // an eighth of the phantom's 48 voxels
    const SectionRun a = section_against_reference(*ctx, axial, Encoding::Bc4, std::nullopt, "axial_a");
    const SectionRun b = section_against_reference(*ctx, moved, Encoding::Bc4, std::nullopt, "axial_b");
    EXPECT_NE(a.picture.rgba, b.picture.rgba);
    expect_no_validation_messages(*ctx);
}

TEST(Section, PreClassifiedEncodingsAreRefusedByName) {
    auto ctx = make_context();
    SectionSpec axial;
    axial.axis = 2;
    expect_error([&] { section_against_reference(*ctx, axial, Encoding::Rgba8, std::nullopt, "rgba8"); },
                 {"scalar encoding"});
}

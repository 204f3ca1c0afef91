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

// Caps (issue 14, item 3, the section in the 3D view): with `cap_clip_planes` a clip plane
// shows, where it cuts the volume, the section there. Seen from the side the plane cuts away
// the cap is in front of what it keeps: there the picture is exactly what a section view of
// the plane seen from the same camera shows (the cap sits 1e-4 voxel inside the kept side:
// bound 2/255), and elsewhere the clipped rendering's. Seen from the kept side the cap is
// behind the volume. With a window/level the cap is the section's grayscale. All match the
// CPU reference, which caps the same way (measured 43.6 dB in front, where the cap's outline
// pixels rasterise differently from the rays that meet the plane, 54.0 dB behind and 59.3 dB
// in the window; bound 40).
TEST(Section, CapShowsTheSectionOfItsClipPlane) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = write_tf("phantom_cap", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 0.9, 0.8]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
    spec.encoding = Encoding::Bc4;
    spec.bricking.division = {2, 1, 2};
    const Volume phantom = make_shepp_logan_3d(48);
    const ClipPlane plane = glm::dvec4(glm::normalize(glm::dvec3(1, 0.2, 0)), 2.0);
    // The cut-away side (-x), the kept side, and the cut-away side in a grayscale window.
    std::vector<bool> on_plane;  // pixels whose ray meets the plane in the volume (run 0's section)
    for (const int run : {0, 1, 2}) {
        const double azimuth = run == 1 ? 35.0 : -35.0;
        const bool front = azimuth < 0;
        const std::string name = run == 0 ? "front" : run == 1 ? "behind" : "front, window";
        CameraParams cam;
        cam.azimuth_deg = azimuth, cam.elevation_deg = 20;
        RenderSpec r;
        r.width = r.height = 96;
        r.clip_planes = {plane};
        r.cap_clip_planes = true;
        if (run == 2) r.window_level = WindowLevel{0.4, 0.5};
        const PreparedScene capped = scene_of(spec, phantom, cam, r, pool);
        RenderSpec open = r, sec = r;
        open.cap_clip_planes = sec.cap_clip_planes = false;
        sec.clip_planes.clear();  // the plane itself would cut its own polygons
        sec.section = SectionSpec{-1, 0.0, plane};
        const HeadlessResult capped_run = render_headless(*ctx, capped, pool);
        const Rgba8Image& with_caps = capped_run.picture;
        const Rgba8Image clipped = render_headless(*ctx, scene_of(spec, phantom, cam, open, pool), pool).picture;
        const Rgba8Image section = render_headless(*ctx, scene_of(spec, phantom, cam, sec, pool), pool).picture;
        write_png_rgba8(output_dir() + "/capped_" + std::to_string(run) + ".png", with_caps);
        EXPECT_LT(compare_images(with_caps, clipped).psnr, 35.0) << name << ": the cap is there";
        const ReferenceImage ref = render_scene_reference(capped, capped_run.camera, 0.1, pool);
        std::vector<float> rf(ref.rgb.begin(), ref.rgb.end());
        write_png_rgba8(output_dir() + "/capped_" + std::to_string(run) + "_reference.png",
                        rgba8_from_rgb(rf, r.width, r.height));
        const ImageDiff against_ref = compare_images(rgb_from_rgba8(with_caps), rf, r.width, r.height);
        std::cout << "caps, " << name << ": PSNR " << against_ref.psnr << " dB against the CPU reference\n";
        EXPECT_GE(against_ref.psnr, 40.0) << name;
        if (!front) continue;
        // Where the section met the volume (not the background), the capped picture is the section.
        const glm::vec3 bg = r.background;
        double worst_cap = 0;
        std::size_t cap_pixels = 0, other_pixels = 0, others_off = 0;
        // Through the TF no value there is the background's colour; in the window black is.
        if (run == 0) {
            on_plane.clear();
            for (std::size_t i = 0; i < section.rgba.size(); i += 4) {
                bool background = true;
                for (int c = 0; c < 3; ++c) background &= std::abs(section.rgba[i + c] - bg[c] * 255.0f) < 0.5f;
                on_plane.push_back(!background);
            }
        }
        for (std::size_t i = 0; i < section.rgba.size(); i += 4) {
            const bool background = !on_plane[i / 4];
            double d = 0;
            for (int c = 0; c < 3; ++c)
                d = std::max<double>(d, std::abs(int(with_caps.rgba[i + c]) - int((background ? clipped : section).rgba[i + c])));
            if (background) {
                ++other_pixels;
                others_off += d > 2;
            } else {
                ++cap_pixels;
                worst_cap = std::max(worst_cap, d);
            }
        }
        std::cout << "caps, " << name << ": " << cap_pixels << " pixels of cap, max |diff| against the section " << worst_cap
                  << "; " << others_off << " of " << other_pixels << " other pixels off the clipped rendering by > 2/255\n";
        EXPECT_GT(cap_pixels, 500u);
        EXPECT_LE(worst_cap, 2.0);
        // The cap's outline could rasterise a pixel apart from the section's (its polygons lie
        // 1e-4 voxel inside): measured 0 pixels, bound 40.
        EXPECT_LE(others_off, 40u);
    }
    expect_no_validation_messages(*ctx);
}

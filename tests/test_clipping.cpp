// Clipping (issue 14, item 2): a crop box per volume, in voxels of the file's grid, and
// world-space clip planes that cut the slice polygons, the same in the CPU reference.
#include <iostream>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "render/slice_geometry.h"
#include "scene/gpu_scene.h"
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

std::string phantom_tf() {
    return write_tf("phantom", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 0.9, 0.8]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.08], [1, 0.4]]})");
}

RenderSpec small_render() {
    RenderSpec r;
    r.width = r.height = 80;
    r.spacing = 0.5;
    return r;
}

CameraParams oblique_camera() {
    CameraParams cam;
    cam.azimuth_deg = 35;
    cam.elevation_deg = 25;
    return cam;
}

double max_channel_diff(const Rgba8Image& a, const Rgba8Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(double(a.rgba[i]) - b.rgba[i]));
    return m;
}

ImageDiff against(const Rgba8Image& picture, const ReferenceImage& ref) {
    std::vector<float> rf(ref.rgb.begin(), ref.rgb.end());
    return compare_images(rgb_from_rgba8(picture), rf, ref.width, ref.height);
}

}  // namespace

TEST(Clipping, PolygonClipKeepsThePositiveSideWithItsTextureCoordinates) {
    SliceBox box;  // the unit cube, texture = position
    SlicePolygon square = cut_box(box, {0, 0, 1}, 0.5);
    ASSERT_EQ(square.count, 4u);
    // x + y >= 1: the triangle at the corner (1, 1).
    SlicePolygon tri = square;
    clip_polygon(tri, ClipPlane(1, 1, 0, -1));
    ASSERT_EQ(tri.count, 3u);
    for (uint32_t i = 0; i < tri.count; ++i) {
        const auto& v = tri.v[i];
        EXPECT_GE(v.pos[0] + v.pos[1], 1.0 - 1e-6);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(v.tex[k], v.pos[k], 1e-6) << "texture follows position";
    }
    // A plane that keeps nothing, and one that keeps everything.
    SlicePolygon none = square;
    clip_polygon(none, ClipPlane(1, 0, 0, -2));
    EXPECT_EQ(none.count, 0u);
    SlicePolygon all = square;
    clip_polygon(all, ClipPlane(1, 0, 0, 5));
    EXPECT_EQ(all.count, 4u);
    // A hexagon (the cube cut across its diagonal) clipped by six planes grows, within bounds.
    SlicePolygon hex = cut_box(box, glm::normalize(glm::dvec3(1, 1, 1)), std::sqrt(3.0) / 2);
    ASSERT_EQ(hex.count, 6u);
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 n(0.0);
        n[a] = 1;
        clip_polygon(hex, ClipPlane(n, -0.1));
        clip_polygon(hex, ClipPlane(-n, 0.9));
    }
    EXPECT_GE(hex.count, 6u);
    EXPECT_LE(hex.count, 12u);
}

TEST(Clipping, ParsesCropAndPlanesAndRefusesNonsense) {
    CropBox c = parse_crop("0:64,:,10:", "--crop");
    EXPECT_EQ(c.begin, (std::array<uint32_t, 3>{0, 0, 10}));
    EXPECT_EQ(c.end, (std::array<uint32_t, 3>{64, UINT32_MAX, UINT32_MAX}));
    expect_error([] { parse_crop("0:64,:", "--crop"); }, {"--crop", "X0:X1"});
    expect_error([] { parse_crop("5:5,:,:", "--crop"); }, {"--crop", "end after"});
    expect_error([] { parse_crop("a:5,:,:", "--crop"); }, {"--crop"});
    ClipPlane p = parse_clip_plane("0,0,2,4", "--clip-plane");
    EXPECT_DOUBLE_EQ(p.z, 1.0);
    EXPECT_DOUBLE_EQ(p.w, 2.0) << "normalised: d in world units";
    expect_error([] { parse_clip_plane("0,0,0,1", "--clip-plane"); }, {"--clip-plane", "normal"});
    expect_error([] { parse_clip_plane("1,0,0", "--clip-plane"); }, {"--clip-plane", "NX,NY,NZ,D"});

    Scene s = parse_scene(R"({"volumes": [{"path": "v.nrrd", "crop": [[1, 9], [0, 4], [2, 3]]}],
        "render": {"clip_planes": [[1, 0, 0, 0], [0, 3, 4, -5]]}})", "s.json", "");
    ASSERT_TRUE(s.volumes[0].crop);
    EXPECT_EQ(s.volumes[0].crop->begin, (std::array<uint32_t, 3>{1, 0, 2}));
    EXPECT_EQ(s.volumes[0].crop->end, (std::array<uint32_t, 3>{9, 4, 3}));
    ASSERT_EQ(s.render.clip_planes.size(), 2u);
    EXPECT_NEAR(s.render.clip_planes[1].y, 0.6, 1e-12);
    EXPECT_NEAR(s.render.clip_planes[1].w, -1.0, 1e-12);
    expect_error([] { parse_scene(R"({"volumes": [{"path": "v", "crop": [[4, 2], [0, 1], [0, 1]]}]})", "s.json", ""); },
                 {"s.json", "crop"});
    expect_error([] { parse_scene(R"({"volumes": [{"path": "v"}], "render": {"clip_planes": [[0, 0, 0, 1]]}})",
                                  "s.json", ""); },
                 {"s.json", "clip_planes"});
}

TEST(Clipping, CropOutsideTheVolumeNamesTheFileAndTheDims) {
    WorkerPool pool(1);
    VolumeSpec spec;
    spec.path = "phantom.nrrd";
    spec.crop = CropBox{{0, 0, 0}, {41, 10, 10}};
    Volume v = make_shepp_logan_3d(40);
    v.source = "phantom.nrrd";
    expect_error([&] { prepare_volume(spec, std::move(v), small_render(), pool); },
                 {"phantom.nrrd", "crop 0:41", "axis x", "40x40x40"});
}

// The crop keeps its place: a cropped, rotated volume renders as the sub-volume cut out by
// hand and placed at the crop's centre (rotated with the volume) renders. Same voxels, same
// box in the world, so the same pixels: bound 0 (one ulp of float position could flip a
// rounding, so 1/255 is allowed per channel).
TEST(Clipping, CropBoxEqualsTheSubVolumePlacedWhereItLay) {
    auto ctx = make_context();
    WorkerPool pool(2);
    const Volume whole = make_shepp_logan_3d(40);
    const std::array<uint32_t, 3> begin{8, 0, 4}, end{32, 40, 36};
    VolumeSpec cropped;
    cropped.tf = phantom_tf();
    cropped.encoding = Encoding::Bc4;
    cropped.rotate_axis = {0, 0, 1};
    cropped.rotate_deg = 30;
    cropped.crop = CropBox{begin, end};
    VolumeSpec by_hand = cropped;
    by_hand.crop.reset();
    glm::dvec3 offset;
    std::array<uint32_t, 3> size{};
    for (int a = 0; a < 3; ++a) {
        size[a] = end[a] - begin[a];
        offset[a] = ((begin[a] + end[a]) / 2.0 - whole.dims[a] / 2.0) * whole.spacing[a];
    }
    by_hand.translate = glm::dvec3(glm::rotate(glm::dmat4(1.0), glm::radians(30.0), glm::dvec3(0, 0, 1)) *
                                   glm::dvec4(offset, 0.0));
    PreparedScene a = scene_of(cropped, whole, oblique_camera(), small_render(), pool);
    PreparedScene b = scene_of(by_hand, crop(whole, begin, size), oblique_camera(), small_render(), pool);
    EXPECT_EQ(a.volumes[0].dims, size);
    EXPECT_NEAR(glm::length(a.centre - b.centre), 0.0, 1e-9);
    auto ra = render_headless(*ctx, a, pool), rb = render_headless(*ctx, b, pool);
    write_png_rgba8(output_dir() + "/crop.png", ra.picture);
    write_png_rgba8(output_dir() + "/by_hand.png", rb.picture);
    EXPECT_LE(max_channel_diff(ra.picture, rb.picture), 1.0);
    // Only the box is encoded: 24x40x32 voxels of BC4 against 40^3.
    EXPECT_LT(ra.texture_bytes, 40u * 40 * 40 / 2);
    // And the crop shows less than the whole.
    PreparedScene full = scene_of([&] { VolumeSpec s = cropped; s.crop.reset(); return s; }(), whole,
                                  oblique_camera(), small_render(), pool);
    EXPECT_GT(max_channel_diff(render_headless(*ctx, full, pool).picture, ra.picture), 20.0);
    expect_no_validation_messages(*ctx);
}

// Two clip planes, one oblique, cut a bricked rgba8 volume and a scalar one; the render equals
// the CPU reference clipped the same way, and is far from the unclipped reference (the planes
// do cut). At eight steps a slice the shader cuts each slab at the planes: measured 55.1 dB,
// bound 50 (slabs that ran up to half a slice past the planes measured 39.4 dB).
TEST(Clipping, ClipPlanesMatchTheReference) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec rgba, scalar;
    rgba.tf = scalar.tf = phantom_tf();
    rgba.encoding = Encoding::Rgba8;
    rgba.bricking.division = {2, 2, 1};
    scalar.encoding = Encoding::R16;
    scalar.translate = {30, 0, 0};
    RenderSpec r = small_render();
    r.clip_planes = {ClipPlane(1, 0.3, 0, 0) / glm::length(glm::dvec3(1, 0.3, 0)), ClipPlane(0, 0, -1, 8)};
    std::vector<std::pair<VolumeSpec, Volume>> vols;
    vols.emplace_back(rgba, make_shepp_logan_3d(40));
    vols.emplace_back(scalar, make_shepp_logan_3d(40));
    PreparedScene s = scene_of(std::move(vols), oblique_camera(), r, pool);
    auto res = render_headless(*ctx, s, pool);
    ReferenceImage clipped = render_scene_reference(s, res.camera, 0.1, pool, ReferenceTruth::Texels);
    PreparedScene open = s;
    open.scene.render.clip_planes.clear();
    ReferenceImage unclipped = render_scene_reference(open, res.camera, 0.1, pool, ReferenceTruth::Texels);
    const ImageDiff d = against(res.picture, clipped), far = against(res.picture, unclipped);
    std::cout << "clip planes: PSNR " << d.psnr << " dB against the clipped reference, " << far.psnr
              << " dB against the unclipped one\n";
    write_png_rgba8(output_dir() + "/clipped_gpu.png", res.picture);
    EXPECT_GT(d.psnr, 50.0);
    EXPECT_LT(far.psnr, d.psnr - 10.0);
    expect_no_validation_messages(*ctx);
}

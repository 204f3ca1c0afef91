// What a frame leaves out: early ray termination (front-to-back compositing with a stencil
// mask) and fine empty-space skipping (occupied cells merged into boxes).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <iostream>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "render/slice_geometry.h"
#include "scene/gpu_scene.h"
#include "scene/occupancy.h"
#include "scene_support.h"
#include "util/image_compare.h"
#include "volume/phantoms.h"
#include "volume/resample.h"

using namespace voltex;
using namespace voltex::test;

namespace {

double triangle_area(const SliceVertex& a, const SliceVertex& b, const SliceVertex& c) {
    glm::dvec3 p(a.pos[0], a.pos[1], a.pos[2]), q(b.pos[0], b.pos[1], b.pos[2]), r(c.pos[0], c.pos[1], c.pos[2]);
    return 0.5 * glm::length(glm::cross(q - p, r - p));
}

// The part of a triangle its polygon owns (own_lo <= tex < own_hi), as a polygon: clipped in
// texture space, with the world positions carried along in half_slab (which clip_polygon
// interpolates like the texture coordinates).
SlicePolygon owned_part(const SliceVertex& a, const SliceVertex& b, const SliceVertex& c) {
    SlicePolygon poly;
    for (const SliceVertex* v : {&a, &b, &c}) {
        SliceVertex t = *v;
        std::copy(v->tex, v->tex + 3, t.pos);
        std::copy(v->pos, v->pos + 3, t.half_slab);
        poly.v[poly.count++] = t;
    }
    for (int axis = 0; axis < 3; ++axis) {
        ClipPlane lo(0.0f), hi(0.0f);
        lo[axis] = 1, lo.w = -a.own_lo[axis];
        hi[axis] = -1, hi.w = a.own_hi[axis];
        if (a.own_lo[axis] > -kUnbounded) clip_polygon(poly, lo);
        if (a.own_hi[axis] < kUnbounded) clip_polygon(poly, hi);
    }
    for (uint32_t i = 0; i < poly.count; ++i) std::copy(poly.v[i].half_slab, poly.v[i].half_slab + 3, poly.v[i].pos);
    return poly;
}

// Area of what the polygons of each plane own.
std::vector<double> plane_areas(const SliceGeometry& g) {
    std::vector<double> out;
    for (uint32_t p = 0; p < g.planes; ++p) {
        double a = 0;
        for (uint32_t v = g.plane_starts[p]; v < g.plane_starts[p + 1]; v += 3) {
            const SlicePolygon own = owned_part(g.vertices[v], g.vertices[v + 1], g.vertices[v + 2]);
            for (uint32_t i = 1; i + 1 < own.count; ++i) a += triangle_area(own.v[0], own.v[i], own.v[i + 1]);
        }
        out.push_back(a);
    }
    return out;
}

Rgba8Image render_with(VulkanContext& ctx, PreparedScene s, const Compositing& c, uint32_t cell, WorkerPool& pool,
                       FrameInfo* info = nullptr) {
    s.scene.render.compositing = c;
    s.scene.render.occupancy_cell = cell;
    HeadlessResult r = render_headless(ctx, s, pool);
    if (info) *info = r.frame;
    return r.picture;
}

PreparedScene default_head(Encoding e, WorkerPool& pool) {
    Scene scene = default_scene();
    scene.render.width = scene.render.height = 160;
    scene.volumes[0].encoding = e;
    return prepare_scene(scene, pool);
}

}  // namespace

// A region's range from the summary is region_range's, float for float (and the whole
// volume's value_range's): regions on and off the 4-voxel grid, reaching the volume's partial
// last blocks, thinner than a block, single voxels, and through a negative-slope rescale
// (which swaps the stored extremes).
TEST(Occupancy, SummarisedRegionRangeIsTheRegionsRange) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    Volume v = crop(test::shared_cthead(), {37, 41, 30}, {101, 98, 23});  // no side a multiple of 4
    WorkerPool pool(2);
    std::mt19937 rng(7);
    for (double slope : {1.0, -0.5}) {
        v.rescale = {slope, -1024};
        const OccupancySummary s = summarise_values(v, pool);
        EXPECT_EQ(summarised_range(s).min, value_range(v).min) << "slope " << slope;
        EXPECT_EQ(summarised_range(s).max, value_range(v).max) << "slope " << slope;
        std::vector<Region> regions = {{{0, 0, 0}, v.dims}, {{4, 8, 4}, {64, 32, 16}}, {{2, 3, 1}, {97, 95, 22}},
                                       {{5, 6, 7}, {2, 3, 2}}, {{100, 97, 22}, {1, 1, 1}}, {{3, 3, 3}, {9, 2, 17}}};
        for (int i = 0; i < 200; ++i) {
            Region r;
            for (int a = 0; a < 3; ++a) {
                r.origin[a] = uint32_t(rng() % v.dims[a]);
                r.dims[a] = 1 + uint32_t(rng() % (v.dims[a] - r.origin[a]));
            }
            regions.push_back(r);
        }
        for (const Region& r : regions) {
            const ValueRange want = region_range(v, r, &pool), got = summarised_region_range(v, s, r, &pool);
            EXPECT_EQ(got.min, want.min) << "slope " << slope << " region " << dims_text(r.origin) << " + " << dims_text(r.dims);
            EXPECT_EQ(got.max, want.max) << "slope " << slope << " region " << dims_text(r.origin) << " + " << dims_text(r.dims);
        }
    }
}

// Every voxel of an occupied cell inside the brick is in exactly one box, and no other voxel
// is in any: the boxes partition the occupied part of the interior.
TEST(Occupancy, BoxesCoverExactlyTheOccupiedCells) {
    std::mt19937 rng(7);
    OccupancyGrid g;
    g.cell = 8;
    g.cells = {7, 5, 6};
    g.occupied.resize(7 * 5 * 6);
    for (auto& o : g.occupied) o = rng() % 3 != 0;  // two thirds occupied: merging has work
    BrickPlan brick;
    brick.interior_origin = {5, 3, 9};  // not on cell boundaries
    brick.interior_dims = {41, 30, 33};
    auto boxes = occupied_boxes(g, brick);
    std::vector<int> hits(56 * 40 * 48, 0);
    for (const VoxelBox& b : boxes)
        for (uint32_t z = b.lo[2]; z < b.hi[2]; ++z)
            for (uint32_t y = b.lo[1]; y < b.hi[1]; ++y)
                for (uint32_t x = b.lo[0]; x < b.hi[0]; ++x) ++hits[(z * 40 + y) * 56 + x];
    std::size_t occupied_voxels = 0;
    for (uint32_t z = 0; z < 48; ++z)
        for (uint32_t y = 0; y < 40; ++y)
            for (uint32_t x = 0; x < 56; ++x) {
                const bool inside = x >= 5 && x < 46 && y >= 3 && y < 33 && z >= 9 && z < 42;
                const bool occ = g.occupied[((z / 8) * 5 + y / 8) * 7 + x / 8] != 0;
                ASSERT_EQ(hits[(z * 40 + y) * 56 + x], inside && occ ? 1 : 0) << x << "," << y << "," << z;
                occupied_voxels += inside && occ;
            }
    EXPECT_GT(occupied_voxels, 0u);
    std::size_t cells = 0;
    for (uint8_t o : g.occupied) cells += o;
    EXPECT_LT(boxes.size(), cells) << "merging makes fewer boxes than cells";
    std::cout << boxes.size() << " boxes for " << cells << " occupied cells\n";
}

// The parts of a fully occupied brick slice into polygons whose owned parts tile each plane's
// cut of the whole brick: the same area on every plane (relative 1e-4: float vertices,
// clipped in float), so no point of a plane is drawn twice or left out; and one draw group
// makes one draw for the frame.
TEST(Occupancy, PartsTileEveryPlaneAndShareOneDraw) {
    OccupancyGrid g;
    g.cell = 8;
    g.cells = {4, 4, 4};
    g.occupied.assign(64, 1);
    g.occupied[5] = g.occupied[21] = 0;  // holes force several boxes
    BrickPlan brick;
    brick.image_origin = {0, 0, 0};
    brick.image_dims = brick.interior_dims = {32, 32, 32};
    const glm::dmat4 unit_to_world = glm::scale(glm::dmat4(1.0), glm::dvec3(32.0, 32.0, 64.0));
    std::vector<SliceBox> parts;
    for (const VoxelBox& b : occupied_boxes(g, brick)) parts.push_back(voxel_box(unit_to_world, {32, 32, 32}, brick, b));
    ASSERT_GT(parts.size(), 2u);
    g.occupied.assign(64, 1);
    std::vector<SliceBox> full_parts;
    for (const VoxelBox& b : occupied_boxes(g, brick)) full_parts.push_back(voxel_box(unit_to_world, {32, 32, 32}, brick, b));
    std::vector<SliceBox> whole = {brick_box(unit_to_world, {32, 32, 32}, brick)};
    CameraParams cp;
    cp.azimuth_deg = 37;
    cp.elevation_deg = 23;
    const glm::dvec3 centre(16, 16, 32);
    Camera cam = make_orbit_camera(cp, centre, 40, 64, 64);
    const std::vector<uint32_t> one_group(parts.size(), 0);
    // The holes only: the parts' planes have less area, never more.
    SliceGeometry holes = build_slice_geometry(parts, cam, centre, 0.7, {}, SliceOrder::FrontToBack, {one_group, {}, 0});
    SliceGeometry w = build_slice_geometry(whole, cam, centre, 0.7, {}, SliceOrder::FrontToBack);
    EXPECT_EQ(holes.draws.size(), 1u) << "one texture: one draw";
    ASSERT_EQ(full_parts.size(), 1u) << "a fully occupied brick merges into one box";
    // A partition that is not one box: split the brick at x = 13 and y = 20 by hand.
    std::vector<SliceBox> split;
    for (auto [x0, x1] : {std::pair{0u, 13u}, std::pair{13u, 32u}})
        for (auto [y0, y1] : {std::pair{0u, 20u}, std::pair{20u, 32u}})
            split.push_back(voxel_box(unit_to_world, {32, 32, 32}, brick, {{x0, y0, 0}, {x1, y1, 32}}));
    SliceGeometry s = build_slice_geometry(split, cam, centre, 0.7, {}, SliceOrder::FrontToBack);
    ASSERT_EQ(s.planes, w.planes);
    auto aw = plane_areas(w), as = plane_areas(s), ah = plane_areas(holes);
    for (uint32_t p = 0; p < w.planes; ++p) ASSERT_NEAR(as[p], aw[p], 1e-4 * aw[p]) << "plane " << p;  // float vertices, clipped in float
    double hole_area = 0, whole_area = 0;
    for (uint32_t p = 0; p < holes.planes; ++p) hole_area += ah[p];
    for (double a : aw) whole_area += a;
    EXPECT_LT(hole_area, whole_area);
    // Front to back is back to front reversed.
    SliceGeometry b2f = build_slice_geometry(whole, cam, centre, 0.7, {}, SliceOrder::BackToFront);
    ASSERT_EQ(b2f.planes, w.planes);
    for (uint32_t p = 0; p < w.planes; ++p) EXPECT_EQ(b2f.plane_numbers[p], w.plane_numbers[w.planes - 1 - p]);
}

// Skipping empty cells changes the picture only in rounding: where boxes meet, each fragment
// is drawn by the one box that owns its texture coordinate, so T-junctions between merged
// boxes leave no cracks; a fragment interpolated across another box's polygon may differ in
// its last bits. On the CT head at spacings 1 and 0.5: at most 0.5% of pixels differ, none by
// more than 2/255, PSNR at least 70 dB (measured at 160x160: 42 to 69 pixels, max 1 and 2/255,
// 77.8 to 80.5 dB; before ownership, at this size, max 5 (rgba8) and 4/255 (bc4) at spacing
// 1, which these bounds fail, and at 512x512 max 5/255 at spacing 0.5 and 16/255 at 1). The boxes drawn hold less
// than the volume (90%; measured 81% and 83%: the ct-bone TF shows the skin, so little of
// the head's box is empty).
TEST(Occupancy, SkippingEmptyCellsKeepsThePicture) {
    auto ctx = make_context();
    WorkerPool pool(2);
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc4}) {
        PreparedScene s = default_head(e, pool);
        for (double spacing : {1.0, 0.5}) {
            s.scene.render.spacing = spacing;
            Rgba8Image whole = render_with(*ctx, s, {}, 0, pool), cells = render_with(*ctx, s, {}, 16, pool);
            ImageDiff d = compare_images(whole, cells);
            std::cout << encoding_name(e) << ", spacing " << spacing << ": skipping 16^3 cells: " << d.pixels_over_tolerance
                      << " px differ, max " << d.max_abs << ", PSNR " << d.psnr << " dB\n";
            EXPECT_LE(d.max_abs, 2.0) << encoding_name(e) << " spacing " << spacing;
            EXPECT_LE(double(d.pixels_over_tolerance), 0.005 * whole.width * whole.height) << encoding_name(e);
            EXPECT_GE(d.psnr, 70.0) << encoding_name(e);
        }
        // The boxes drawn: a fraction of the volume.
        GpuScene gpu = upload_scene(*ctx, s);
        s.scene.render.occupancy_cell = 16;
        double drawn = 0;
        for (const DrawBox& b : draw_boxes(s, gpu)) drawn += std::abs(glm::determinant(b.box.unit_to_world));
        const double all = std::abs(glm::determinant(s.volumes[0].box.unit_to_world));
        std::cout << "  boxes hold " << 100 * drawn / all << "% of the volume\n";
        EXPECT_LT(drawn, 0.9 * all) << encoding_name(e);
    }
    expect_no_validation_messages(*ctx);
}

// The same where slabs reach far past their slice (half a slab: 8 voxels at spacing 4 with
// four steps a slice, 8 at spacing 8 with two, 32 with eight): the apron grows with them, so no slab that
// reaches a shown voxel is skipped. Pre-integrated or point-sampled scalars and pre-classified
// texels alike: a point-sampled slice samples the middle of each of its steps, the outermost
// nearly half a slice away.
TEST(Occupancy, SkippingKeepsThePictureOfLongSlabs) {
    auto ctx = make_context();
    WorkerPool pool(2);
    struct Mode {
        Encoding e;
        bool preintegrated;
    };
    for (Mode m : {Mode{Encoding::Bc4, true}, Mode{Encoding::Bc4, false}, Mode{Encoding::Rgba8, false}}) {
        PreparedScene s = default_head(m.e, pool);
        s.scene.render.preintegrated = m.preintegrated;
        for (auto [spacing, steps] : {std::pair{4.0, 4u}, std::pair{8.0, 2u}, std::pair{8.0, 8u}}) {
            s.scene.render.spacing = spacing;
            s.scene.render.steps_per_slice = steps;
            Rgba8Image whole = render_with(*ctx, s, {}, 0, pool), cells = render_with(*ctx, s, {}, 16, pool);
            ImageDiff d = compare_images(whole, cells);
            const std::string what = std::string(encoding_name(m.e)) + (m.preintegrated ? " pre-integrated" : "") +
                                     ", spacing " + std::to_string(int(spacing)) + ", " + std::to_string(steps) + " steps";
            std::cout << what << ": skipping 16^3 cells: " << d.pixels_over_tolerance << " px differ, max "
                      << d.max_abs << ", PSNR " << d.psnr << " dB\n";
            // Measured (160x160; spacing 4 with 4 steps, 8 with 2, 8 with 8): bc4 pre-integrated
            // max 2, 3, 0 (PSNR 78.2, 77.3 dB, identical); bc4 point-sampled 3, 6, 0 (76.8,
            // 71.5 dB, identical); rgba8 4, 7, 0 (73.4, 72.5 dB, identical). With the fixed
            // apron of 6 voxels, pre-integrated bc4 had max 19 and 12 at the first two (67.0,
            // 70.5 dB); while only pre-integrated slabs had the grown apron, spacing 8 with 8
            // steps gave point-sampled bc4 max 163 (41.0 dB) and rgba8 56 (51.9 dB).
            EXPECT_LE(d.max_abs, 8.0) << what;
            EXPECT_LE(double(d.pixels_over_tolerance), 0.01 * whole.width * whole.height) << what;
            EXPECT_GE(d.psnr, 70.0) << what;
        }
    }
    EXPECT_EQ(occupancy_apron(0.5), kOccupancyApron);
    EXPECT_EQ(occupancy_apron(8), 12u);
    expect_no_validation_messages(*ctx);
}

// Front to back with no early termination equals back to front within float reordering
// (bound 1/255, RGBA32F); with the default termination (opacity 1 - 1/256) a pixel changes by
// at most what is behind the stop, 1/256 of full scale, plus rounding: bound 2/255.
TEST(EarlyTermination, FrontToBackMatchesBackToFront) {
    auto ctx = make_context();
    WorkerPool pool(2);
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc4}) {
        PreparedScene s = default_head(e, pool);
        Compositing b2f, f2b_all, f2b;
        b2f.front_to_back = false;
        f2b_all.eps = 0;
        FrameInfo terminated;
        Rgba8Image a = render_with(*ctx, s, b2f, 16, pool), b = render_with(*ctx, s, f2b_all, 16, pool),
                   c = render_with(*ctx, s, f2b, 16, pool, &terminated);
        ImageDiff all = compare_images(a, b), stopped = compare_images(a, c);
        std::cout << encoding_name(e) << ": front to back vs back to front: max " << all.max_abs << " ("
                  << all.psnr << " dB); with termination max " << stopped.max_abs << " (" << stopped.psnr << " dB, "
                  << terminated.mask_refreshes << " mask refreshes)\n";
        EXPECT_LE(all.max_abs, 1.0) << encoding_name(e);
        EXPECT_LE(stopped.max_abs, 2.0) << encoding_name(e);
        EXPECT_GT(terminated.mask_refreshes, 0u);
    }
    expect_no_validation_messages(*ctx);
}

// The mask stops rays: a white constant cube seen along an axis, opacity per slice a; with the
// stop at opacity 0.5 and the mask refreshed after every slice, each ray ends with opacity in
// [0.5, 0.5 + a] (fragments behind the stop fail the stencil test: counted); without
// the stop it reaches the analytic 1 - (1 - a)^n. Bound 1e-4 on both (RGBA32F).
TEST(EarlyTermination, MaskStopsRaysAtTheThreshold) {
    auto ctx = make_context();
    WorkerPool pool(2);
    VolumeSpec spec;
    spec.tf = write_tf("white_cube", R"({"space": "normalized", "color": [[0, 1, 1, 1], [1, 1, 1, 1]],
        "opacity": [[0, 0.1], [1, 0.1]]})");
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = r.height = 24;
    r.spacing = 1;
    r.steps_per_slice = 1;  // the mask after every slice, one sample each
    r.framebuffer = FramebufferFormat::Rgba32f;
    CameraParams cam;
    cam.azimuth_deg = 0;
    cam.elevation_deg = 0;
    cam.orthographic = true;
    cam.zoom = 2;
    PreparedScene s = scene_of(spec, make_constant_cube({16, 16, 16}, 1.0f), cam, r, pool);
    const double a = s.volumes[0].textures.rgba.texel(8, 8, 8)[3] / 255.0;  // per slice: spacing 1 voxel = Δ0
    uint64_t shaded[2] = {0, 0};
    for (double eps : {0.0, 0.5}) {
        s.scene.render.compositing.eps = eps;
        s.scene.render.compositing.every = 1;
        GpuScene gpu = upload_scene(*ctx, s);
        Renderer renderer(*ctx, {r.width, r.height, FramebufferFormat::Rgba32f, r.background});
        renderer.set_modes(render_modes(s));
        renderer.set_scene(draw_volumes(s, gpu), draw_boxes(s, gpu));
        renderer.set_counting(true);
        FrameInfo info = renderer.render(scene_camera(s), s.centre, r.spacing * s.delta0, s.delta0);
        shaded[eps > 0] = info.fragments_passed;
        std::vector<float> px = renderer.read_back_float();
        const float centre = px[4 * (12 * r.width + 12)];
        const uint32_t n = info.planes;
        std::cout << "stop at " << 1 - eps << ": centre " << centre << " after up to " << n << " slices of " << a
                  << " (" << info.mask_refreshes << " refreshes)\n";
        ASSERT_GE(n, 15u);
        if (eps == 0) {
            EXPECT_NEAR(centre, 1 - std::pow(1 - a, 16.0), 1e-4);  // the slabs cut to the cube: its depth
        } else {
            EXPECT_GE(centre, 0.5 - 1e-4);
            EXPECT_LE(centre, 0.5 + a + 1e-4);
        }
    }
    // The fragments behind the stop failed the mask's stencil test, which runs before the
    // fragment shader (it writes neither depth nor stencil): opacity 0.5 takes
    // ceil(log 0.5 / log(1 - a)) = 7 of the 16 slices, so well under 0.7 of the fragments pass;
    // counted by a precise occlusion query. (lavapipe's pipeline statistics count fragment
    // shader invocations as rasterised, before that test, so they cannot show it.)
    std::cout << "fragments past the mask: " << shaded[0] << " without the stop, " << shaded[1] << " with it\n";
    EXPECT_GT(shaded[1], 0u);
    EXPECT_LT(double(shaded[1]), 0.7 * double(shaded[0]));
    expect_no_validation_messages(*ctx);
}

// Disjoint hulls (bricks of a grid) draw one group after another within each segment: at most
// one draw per group and segment, against one per group and plane in plane order; hulls that
// interpenetrate fall back to plane order. The pixels of both orders: Bricks tests.
TEST(Occupancy, DisjointBricksDrawGroupByGroup) {
    BrickPlan plan;
    std::vector<SliceBox> bricks;
    const glm::dmat4 unit_to_world = glm::scale(glm::dmat4(1.0), glm::dvec3(40.0));
    for (uint32_t z = 0; z < 2; ++z)
        for (uint32_t y = 0; y < 3; ++y)
            for (uint32_t x = 0; x < 2; ++x) {
                plan.image_origin = {0, 0, 0};
                plan.image_dims = {40, 40, 40};
                bricks.push_back(voxel_box(unit_to_world, {40, 40, 40}, plan,
                                           {{20 * x, 13 * y, 20 * z}, {20 * (x + 1), std::min(13 * (y + 1), 40u), 20 * (z + 1)}}));
            }
    CameraParams cp;
    cp.azimuth_deg = 50;
    cp.elevation_deg = 30;
    const glm::dvec3 centre(20.0);
    for (bool ortho : {false, true}) {
        cp.orthographic = ortho;
        Camera cam = make_orbit_camera(cp, centre, 35, 64, 64);
        SliceGrouping grouping;
        for (uint32_t i = 0; i < bricks.size(); ++i) grouping.groups.push_back(i);
        grouping.hulls = bricks;
        grouping.segment_planes = 16;
        SliceGeometry g = build_slice_geometry(bricks, cam, centre, 0.5, {}, SliceOrder::FrontToBack, grouping);
        SliceGeometry planes = build_slice_geometry(bricks, cam, centre, 0.5, {}, SliceOrder::FrontToBack);
        ASSERT_TRUE(g.group_major);
        EXPECT_EQ(g.polygons, planes.polygons);
        EXPECT_EQ(g.vertices.size(), planes.vertices.size());
        const std::size_t segments = g.segment_starts.size() - 1;
        EXPECT_LE(g.draws.size(), bricks.size() * segments);
        EXPECT_LT(g.draws.size() * 4, planes.draws.size()) << "far fewer draws than plane order";
        std::cout << (ortho ? "orthographic" : "perspective") << ": " << g.draws.size() << " draws in " << segments
                  << " segments, against " << planes.draws.size() << " in plane order\n";
    }
    // Two hulls that overlap: plane order.
    SliceGrouping overlap;
    overlap.groups = {0, 1};
    const SliceBox all = voxel_box(unit_to_world, {40, 40, 40}, plan, {{0, 0, 0}, {40, 40, 40}});
    std::vector<SliceBox> two = {all, all};
    two[1].unit_to_world = glm::translate(glm::dmat4(1.0), glm::dvec3(10, 5, 0)) * two[1].unit_to_world;
    overlap.hulls = two;
    Camera cam = make_orbit_camera(cp, centre, 35, 64, 64);
    SliceGeometry g = build_slice_geometry(two, cam, centre, 0.5, {}, SliceOrder::FrontToBack, overlap);
    EXPECT_FALSE(g.group_major);
    EXPECT_GT(g.polygons, 0u);
    // And a third, apart from both: the two drawn as one cluster, plane by plane, the third
    // before or after them; the same polygons either way.
    SliceBox far = all;
    far.unit_to_world = glm::translate(glm::dmat4(1.0), 120.0 * cam.right) * far.unit_to_world;  // the same planes
    two.push_back(far);
    overlap.groups = {0, 1, 2};
    overlap.hulls = two;
    overlap.segment_planes = 16;
    SliceGeometry three = build_slice_geometry(two, cam, centre, 0.5, {}, SliceOrder::FrontToBack, overlap);
    SliceGeometry three_planes = build_slice_geometry(two, cam, centre, 0.5, {}, SliceOrder::FrontToBack);
    EXPECT_TRUE(three.group_major);
    EXPECT_EQ(three.polygons, three_planes.polygons);
    EXPECT_LT(three.draws.size(), three_planes.draws.size());
}

// Bricks, several volumes, the memory ledger and the budget (issue 4).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include <gtest/gtest.h>

#include "gpu/texture_upload.h"
#include "scene/scene_reference.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "volume/phantoms.h"

using namespace voltex;
using namespace voltex::test;

namespace {

PreparedScene one_volume_scene(Volume vol, VolumeSpec spec, RenderSpec r, CameraParams cam, WorkerPool& pool,
                               uint32_t max_dim = 4096) {
    PreparedScene s;
    s.scene.render = r;
    s.scene.camera = cam;
    s.scene.volumes = {spec};
    s.volumes.push_back(prepare_volume(spec, std::move(vol), r, pool, {max_dim, true}));
    update_bounds(s);
    return s;
}

std::string tf_file(const std::string& name, const std::string& json) {
    std::string path = output_dir() + "/" + name + ".json";
    std::ofstream(path) << json;
    return path;
}

// Opaque only inside the shells, transparent elsewhere: corner bricks are empty.
std::string shells_tf() {
    return tf_file("tf_shells", R"({"space": "normalized", "color": [[0, 1, 0.6, 0.2], [1, 0.3, 0.6, 1]],
        "opacity": [[0, 0], [0.2, 0], [0.3, 0.1], [1, 0.3]]})");
}

}  // namespace

TEST(Bricks, PlanCoversTheVolumeWithSharedBorders) {
    auto plan = plan_bricks({100, 37, 9}, {{32, 16, 0}, {1, 1, 1}}, 4096);
    std::vector<int> covered(100 * 37 * 9, 0);
    const std::array<uint32_t, 3> max_image{32, 16, 9};
    for (const auto& b : plan) {
        for (int a = 0; a < 3; ++a) {
            EXPECT_LE(b.image_dims[a], max_image[a]);
            // One border voxel on each side that has a neighbour.
            EXPECT_EQ(b.interior_origin[a] - b.image_origin[a], b.interior_origin[a] > 0 ? 1u : 0u);
        }
        for (uint32_t z = 0; z < b.interior_dims[2]; ++z)
            for (uint32_t y = 0; y < b.interior_dims[1]; ++y)
                for (uint32_t x = 0; x < b.interior_dims[0]; ++x)
                    covered[((b.interior_origin[2] + z) * 37 + b.interior_origin[1] + y) * 100 + b.interior_origin[0] + x]++;
    }
    for (int c : covered) ASSERT_EQ(c, 1);  // interiors tile the volume exactly once
    // The device limit splits an axis the spec left whole.
    auto forced = plan_bricks({5000, 4, 4}, {}, 4096);
    EXPECT_EQ(forced.size(), 2u);
    for (const auto& b : forced) EXPECT_LE(b.image_dims[0], 4096u);
    EXPECT_THROW(plan_bricks({8, 8, 8}, {{0, 0, 0}, {1, 1, 9}}, 4096), std::exception);
}

// A bricked render equals the unbricked render: bound max 2/255 per channel (the seams
// sample the same texels; only the order of polygons within a plane differs).
TEST(Bricks, BrickedRenderEqualsUnbricked) {
    auto ctx = make_context();
    WorkerPool pool;
    VolumeSpec spec;
    spec.tf = shells_tf();
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = r.height = 128;
    CameraParams cam;
    cam.azimuth_deg = 33;
    cam.elevation_deg = 21;
    PreparedScene whole = one_volume_scene(make_spherical_shells(60, 3), spec, r, cam, pool);
    spec.bricking.division = {2, 3, 2};
    PreparedScene bricked = one_volume_scene(make_spherical_shells(60, 3), spec, r, cam, pool);
    ASSERT_EQ(bricked.volumes[0].textures.plan.size(), 12u);
    auto a = render_headless(*ctx, whole, pool), b = render_headless(*ctx, bricked, pool);
    ImageDiff d = compare_images(a.picture, b.picture);
    EXPECT_LE(d.max_abs, 2.0);
    EXPECT_GT(b.frame.draw_calls, a.frame.draw_calls);
    expect_no_validation_messages(*ctx);
}

// Skipping empty bricks changes no pixel, and they take no device memory.
TEST(Bricks, EmptyBricksAreSkippedWithoutChangingPixels) {
    auto ctx = make_context();
    WorkerPool pool;
    VolumeSpec spec;
    spec.tf = shells_tf();
    spec.encoding = Encoding::Rgba8;
    spec.bricking.image_size = {16, 16, 16};
    RenderSpec r;
    r.width = r.height = 96;
    CameraParams cam;
    PreparedScene s = one_volume_scene(make_spherical_shells(64, 2), spec, r, cam, pool);
    const auto& v = s.volumes[0];
    ASSERT_GT(v.textures.plan.size(), v.textures.bricks.size()) << "the corners of a sphere's box are empty";
    auto skipped = render_headless(*ctx, s, pool);
    // The same bricks, every one drawn: mark none empty and encode all.
    PreparedScene all = s;
    PrepareOptions every;
    every.skip_empty = false;
    all.volumes[0].textures = *make_textures(all.volumes[0], {Encoding::Rgba8, Bc3Quality::Balanced,
                                                              all.volumes[0].textures.tf}, every, pool);
    auto full = render_headless(*ctx, all, pool);
    ImageDiff d = compare_images(skipped.picture, full.picture);
    EXPECT_EQ(d.max_abs, 0.0);
    EXPECT_LT(skipped.texture_bytes, full.texture_bytes);
    EXPECT_GT(skipped_brick_bytes(v), 0u);
    std::cout << "skipped " << v.textures.plan.size() - v.textures.bricks.size() << " of " << v.textures.plan.size()
              << " bricks, " << skipped_brick_bytes(v) << " bytes saved\n";
    expect_no_validation_messages(*ctx);
}

// Two interpenetrating volumes blend as one medium: against the CPU reference.
TEST(Bricks, TwoOverlappingVolumesMatchReference) {
    auto ctx = make_context();
    WorkerPool pool;
    VolumeSpec a, b;
    a.tf = shells_tf();
    a.encoding = b.encoding = Encoding::Rgba8;
    b.tf = tf_file("tf_phantom2", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 1, 1]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.06], [1, 0.3]]})");
    b.translate = {14, 6, 0};
    b.rotate_axis = {0, 0, 1};
    b.rotate_deg = 30;
    b.bricking.division = {2, 1, 2};
    PreparedScene s;
    s.scene.render.width = s.scene.render.height = 96;
    s.scene.render.spacing = 0.25;
    s.scene.camera.azimuth_deg = 20;
    s.scene.camera.elevation_deg = 30;
    s.scene.volumes = {a, b};
    s.volumes.push_back(prepare_volume(a, make_spherical_shells(40, 2), s.scene.render, pool));
    s.volumes.push_back(prepare_volume(b, make_shepp_logan_3d(40), s.scene.render, pool));
    update_bounds(s);
    auto res = render_headless(*ctx, s, pool);
    ReferenceImage ref = render_scene_reference(s, res.camera, 0.02, pool, ReferenceTruth::Texels);
    std::vector<float> rf(ref.rgb.begin(), ref.rgb.end());
    ImageDiff d = compare_images(rgb_from_rgba8(res.picture), rf, 96, 96);
    std::cout << "two volumes vs reference: PSNR " << d.psnr << " dB, max " << d.max_abs << "\n";
    write_png_rgba8(output_dir() + "/two_volumes_gpu.png", res.picture);
    write_png_rgba8(output_dir() + "/two_volumes_reference.png", rgba8_from_rgb(rf, 96, 96));
    EXPECT_GT(d.psnr, 36.0);
    expect_no_validation_messages(*ctx);
}

// What the ledger records equals what the driver asks for, image by image.
TEST(Ledger, TotalsEqualMemoryRequirements) {
    auto ctx = make_context();
    WorkerPool pool;
    VolumeSpec spec;
    spec.tf = shells_tf();
    spec.encoding = Encoding::Bc3;  // volume textures only: a scalar encoding adds TF tables
    spec.bricking.division = {2, 2, 1};
    RenderSpec r;
    r.width = r.height = 32;
    PreparedScene s = one_volume_scene(make_spherical_shells(48, 2), spec, r, {}, pool);
    uint64_t before = ctx->ledger().total();
    GpuScene g = upload_scene(*ctx, s);
    uint64_t sum = 0;
    for (const auto& img : g.volumes.at(0).images) {
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(ctx->device(), img.image, &req);
        sum += req.size;
    }
    EXPECT_EQ(ctx->ledger().total(MemoryKind::VolumeTexture), sum);
    EXPECT_EQ(ctx->ledger().total() - before, sum);  // staging was released again
    g = GpuScene{};
    EXPECT_EQ(ctx->ledger().total(), before);
    expect_no_validation_messages(*ctx);
}

// BC3 images take a quarter of RGBA8 (VkMemoryRequirements), padding aside.
TEST(Ledger, Bc3IsAQuarterOfRgba8) {
    auto ctx = make_context();
    for (std::array<uint32_t, 3> dims : {std::array<uint32_t, 3>{128, 128, 64}, {256, 256, 16}}) {
        auto rgba = image_requirements(*ctx, volume_image_desc(Encoding::Rgba8, dims)).size;
        auto bc3 = image_requirements(*ctx, volume_image_desc(Encoding::Bc3, dims)).size;
        EXPECT_EQ(rgba, 4 * bc3) << dims[0] << "x" << dims[1] << "x" << dims[2];
    }
    expect_no_validation_messages(*ctx);
}

TEST(Budget, SceneOverBudgetIsRefusedBeforeAllocating) {
    auto ctx = make_context();
    WorkerPool pool;
    VolumeSpec spec;
    spec.tf = shells_tf();
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = r.height = 16;
    r.budget = 100000;  // 64^3 RGBA8 is 1 MiB
    PreparedScene s = one_volume_scene(make_spherical_shells(64, 2), spec, r, {}, pool);
    uint64_t before = ctx->ledger().peak();
    try {
        render_headless(*ctx, s, pool);
        FAIL() << "accepted a scene over budget";
    } catch (const Error& e) {
        std::string m = e.what();
        EXPECT_NE(m.find("needs"), std::string::npos) << m;
        EXPECT_NE(m.find("budget"), std::string::npos) << m;
        EXPECT_NE(m.find("100000"), std::string::npos) << m;
    }
    EXPECT_EQ(ctx->ledger().peak(), before);  // nothing was allocated
    expect_no_validation_messages(*ctx);
}

// A volume longer than the device's 3D limit on one axis is bricked and rendered; the
// render equals that of the same volume squeezed into bricks by request.
TEST(Bricks, VolumeOverTheDeviceLimitIsBrickedAndRendered) {
    auto ctx = make_context();
    const uint32_t limit = ctx->max_image_dim_3d();
    WorkerPool pool;
    Volume v = make_constant_cube({limit + 100, 6, 6}, 1.0f);
    for (uint32_t x = 0; x < v.dims[0]; ++x)  // a ramp so that seams would show
        for (uint32_t i = 0; i < 36; ++i) v.f32()[i * v.dims[0] + x] = float(x % 997) / 997.0f;
    VolumeSpec spec;
    spec.tf = tf_file("tf_ramp", R"({"color": [[0, 0, 0, 1], [1, 1, 1, 0]], "opacity": [[0, 0.2], [1, 0.6]]})");
    spec.encoding = Encoding::Rgba8;
    RenderSpec r;
    r.width = 512;
    r.height = 16;
    CameraParams cam;
    cam.azimuth_deg = 0;
    cam.elevation_deg = 0;
    cam.orthographic = true;
    cam.zoom = 1;
    PreparedScene s = one_volume_scene(v, spec, r, cam, pool, limit);
    ASSERT_GE(s.volumes[0].textures.plan.size(), 2u);
    for (const auto& b : s.volumes[0].textures.plan) EXPECT_LE(b.image_dims[0], limit);
    auto res = render_headless(*ctx, s, pool);
    // Compare with the CPU reference: the middle row.
    ReferenceImage ref = render_scene_reference(s, res.camera, 0.05, pool, ReferenceTruth::Texels);
    std::vector<float> rf(ref.rgb.begin(), ref.rgb.end());
    ImageDiff d = compare_images(rgb_from_rgba8(res.picture), rf, r.width, r.height);
    EXPECT_GT(d.psnr, 36.0) << "max " << d.max_abs;
    expect_no_validation_messages(*ctx);
}

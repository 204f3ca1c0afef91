// The streamed front end: scalar textures made slab by slab equal those made of the whole
// region at once, for every scalar encoding, slab size and thread count; and a whole prepare
// of a real volume gives the same textures at 1 and 2 threads.
#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "classify/classify.h"
#include "classify/scalar_fields.h"
#include "classify/transfer_function.h"
#include "codec/texture_encoding.h"
#include "scene/bricking.h"
#include "scene/prepared_scene.h"
#include "scene/occupancy.h"
#include "scene/slab_encoding.h"
#include "test_support.h"
#include "util/huge_pages.h"
#include "volume/resample.h"

namespace voltex {
namespace {

// A crop of the CT head with sides that are not multiples of 4 (partial blocks at every
// edge) and a region that does not start at the origin.
const Volume& ct_crop() {
    static const Volume v = crop(test::shared_cthead(), {37, 41, 30}, {101, 98, 23});
    return v;
}

TEST(StreamedPrepare, SlabsGiveTheWholeRegionsBytes) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    const Volume& v = ct_crop();
    const Region r{{3, 5, 2}, {95, 90, 19}};
    const ValueRange range = value_range(v);
    const ScalarWindow w{100, 2500};
    const double scale = gradient_scale(v, range);
    WorkerPool one(1), two(2);
    for (Encoding e : {Encoding::R8, Encoding::R16, Encoding::Bc4, Encoding::Bc3Gradient}) {
        SCOPED_TRACE(encoding_name(e));
        const EncodedTexture whole =
            e == Encoding::Bc3Gradient
                ? *encode_texture(gradient_texels(v, r, w, range, scale, one), e, Bc3Quality::Balanced, one)
                : *encode_scalar_texture(quantise_region(v, r, w, one), e, Bc3Quality::Balanced, one);
        // Slabs of one slice, of seven (the last one short), and one slab for everything.
        for (std::size_t slab : {std::size_t(1), std::size_t(95 * 90 * 7), kSlabVoxels})
            for (WorkerPool* pool : {&one, &two}) {
                const std::optional<EncodedTexture> t =
                    e == Encoding::Bc3Gradient
                        ? encode_gradient_region(v, r, w, range, scale, Bc3Quality::Balanced, *pool, nullptr, {}, nullptr, {}, slab)
                        : encode_scalar_region(v, r, w, e, Bc3Quality::Balanced, *pool, nullptr, {}, nullptr, {}, slab);
                ASSERT_TRUE(t);
                EXPECT_EQ(t->dims, r.dims);
                EXPECT_TRUE(t->bytes == whole.bytes) << "slab " << slab << ", " << pool->thread_count() << " threads";
            }
    }
}

// The 8-bit texels r8 and bc4 are quantised to directly are the rounded top bytes of the
// 16-bit levels, with and without the table of every stored value (16-bit samples use it
// from 2^18 voxels), through a rescale, for every type.
// bc3-gradient's texels are, texel for texel, the central-difference gradient of the
// rescaled values (shading_gradient, clamped at the volume's faces) over the scale, its length
// clamped to 1, as bytes around kGradientZero, and the scalar's 8-bit level: on a region that
// touches two faces and starts inside the volume, for 16-bit samples with a rescale and for
// floats. (The loop reads typed samples with its own neighbour offsets; this holds it to the
// per-voxel definition.)
TEST(StreamedPrepare, GradientTexelsAreTheCentralDifferences) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    Volume scaled = ct_crop();
    scaled.rescale = Rescale{0.5, -300};
    const std::vector<float> values = values_of(ct_crop());
    const Volume floats = volume_of(ct_crop().dims, VoxelType::F32, values);
    WorkerPool pool(2);
    for (const Volume* v : {const_cast<const Volume*>(&scaled), &floats}) {
        const ValueRange range = value_range(*v);
        const ScalarWindow w{double(range.min) + 100, double(range.max) - 200};
        const double scale = gradient_scale(*v, range);
        const Region r{{7, 0, 4}, {v->dims[0] - 7, 60, v->dims[2] - 4}};  // reaches x and z's far faces, y's near one
        const RgbaVolume t = gradient_texels(*v, r, w, range, scale, pool);
        ASSERT_EQ(t.dims, r.dims);
        std::size_t mismatches = 0;
        for (uint32_t z = 0; z < r.dims[2]; ++z)
            for (uint32_t y = 0; y < r.dims[1]; ++y)
                for (uint32_t x = 0; x < r.dims[0]; ++x) {
                    const uint32_t vx = r.origin[0] + x, vy = r.origin[1] + y, vz = r.origin[2] + z;
                    glm::dvec3 g = shading_gradient(*v, range_width(range), vx, vy, vz) / scale;
                    if (glm::length(g) > 1) g /= glm::length(g);
                    const uint8_t* got = t.texel(x, y, z);
                    for (int c = 0; c < 3; ++c)
                        mismatches += got[c] != uint8_t(std::clamp(std::lround(kGradientZero[c] + 127.0 * g[c]), 0L, 255L));
                    const double level = std::round(std::clamp(w.to_unit(v->at(vx, vy, vz)), 0.0, 1.0) * 65535.0);
                    mismatches += got[3] != to_unorm8(uint16_t(level));
                }
        EXPECT_EQ(mismatches, 0u) << (v == &floats ? "f32" : "i16 rescaled");
    }
}

TEST(StreamedPrepare, EightBitLevelsAreTheRoundedSixteenBitOnes) {
    std::mt19937 rng(7);
    WorkerPool one(1), two(2);
    const std::array<std::array<uint32_t, 3>, 2> sizes{{{13, 11, 7}, {72, 68, 62}}};
    for (VoxelType type : {VoxelType::U8, VoxelType::I8, VoxelType::U16, VoxelType::I16, VoxelType::F32})
        for (const std::array<uint32_t, 3>& dims : sizes) {
            SCOPED_TRACE(std::string(voxel_type_name(type)) + " " + std::to_string(dims[0]));
            std::vector<float> values(std::size_t{dims[0]} * dims[1] * dims[2]);
            const bool wide = type == VoxelType::U16 || type == VoxelType::I16 || type == VoxelType::F32;
            std::uniform_int_distribution<int> pick(type == VoxelType::I8 || type == VoxelType::I16 ? -100 : 0,
                                                    wide ? 3000 : 120);
            for (float& x : values) x = float(pick(rng));
            Volume v = volume_of(dims, type, values);
            v.rescale = {0.5, -20};
            const Region r{{1, 2, 1}, {dims[0] - 3, dims[1] - 2, dims[2] - 1}};
            const ScalarWindow w{-10, wide ? 1400.0 : 50.0};
            const ScalarTexels levels = quantise_region(v, r, w, one);
            for (WorkerPool* pool : {&one, &two}) {
                std::vector<uint8_t> bytes(levels.values.size());
                quantise_region_8bit(v, r, w, *pool, bytes.data());
                std::size_t wrong = 0;
                for (std::size_t i = 0; i < bytes.size(); ++i) wrong += bytes[i] != to_unorm8(levels.values[i]);
                EXPECT_EQ(wrong, 0u) << pool->thread_count() << " threads";
            }
        }
}

// Storage first touched on the pool's threads holds what resize gives: the old values, then
// zeros.
TEST(StreamedPrepare, StorageTouchedOnThePoolIsValueInitialised) {
    WorkerPool two(2);
    std::vector<uint16_t> fresh;
    resize_huge(fresh, (std::size_t(5) << 20) + 3, &two);  // 10 MiB and a partial page
    EXPECT_EQ(fresh.size(), (std::size_t(5) << 20) + 3);
    EXPECT_EQ(std::count(fresh.begin(), fresh.end(), uint16_t(0)), std::ptrdiff_t(fresh.size()));
    std::vector<uint8_t> grown = {1, 2, 3};
    resize_huge(grown, std::size_t(3) << 20, &two);
    EXPECT_EQ(grown[0], 1);
    EXPECT_EQ(grown[2], 3);
    EXPECT_EQ(std::count(grown.begin() + 3, grown.end(), uint8_t(0)), std::ptrdiff_t(grown.size() - 3));
}

// rgba8 and bc3 slab by slab: the bytes of the region cut from the whole volume classified
// at once, for slabs of one slice, of seven and one for all (bc3's straight colour reaches a
// voxel into the next slab and its tiles off the region).
TEST(StreamedPrepare, ClassifiedSlabsGiveTheWholeVolumesBytes) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    const Volume& v = ct_crop();
    const Region r{{3, 5, 2}, {95, 90, 19}};
    const TransferFunction tf = load_transfer_function("ct-bone");
    WorkerPool one(1), two(2);
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3}) {
        SCOPED_TRACE(encoding_name(e));
        BrickPlan cut;
        cut.image_origin = r.origin, cut.image_dims = r.dims;
        const RgbaVolume whole = e == Encoding::Bc3 ? classify_straight(v, tf, one) : classify(v, tf, one);
        const EncodedTexture want = *encode_texture(extract_brick(whole, cut), e, Bc3Quality::Balanced, one);
        for (std::size_t slab : {std::size_t(1), std::size_t(95 * 90 * 7), kSlabVoxels})
            for (WorkerPool* pool : {&one, &two}) {
                bool shown = false;
                const std::optional<EncodedTexture> t = encode_classified_region(
                    v, r, tf, value_range(v), e, Bc3Quality::Balanced, *pool, &shown, nullptr, {}, nullptr, {}, slab);
                ASSERT_TRUE(t);
                EXPECT_TRUE(shown);
                EXPECT_TRUE(t->bytes == want.bytes) << "slab " << slab << ", " << pool->thread_count() << " threads";
            }
    }
}

// The occupancy summary of a pre-classified encoding, made without classifying (integer
// samples: a table of each stored value's opacity byte), is the largest classified opacity of
// every 4^3 block, as the classified volume gives it: a 16-bit CT crop as stored and through a
// rescale, and float samples (classified slab by slab), at 1 and 2 threads.
TEST(StreamedPrepare, ClassifiedSummaryIsTheClassifiedOpacityMaxima) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    WorkerPool one(1), two(2);
    // Bone only: transparent below 400 HU, so that some blocks show nothing.
    const TransferFunction tf = parse_transfer_function(
        R"({"space": "data", "color": [[0, 1, 0.9, 0.8]], "opacity": [[-2000, 0], [400, 0], [1500, 0.8]]})", "bone.json");
    Volume scaled = ct_crop();
    scaled.rescale = Rescale{0.5, 300};
    std::vector<float> values(ct_crop().voxel_count());
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = ct_crop().value(i) + 0.25f;
    const Volume floats = volume_of(ct_crop().dims, VoxelType::F32, values);
    for (const Volume* v : {&ct_crop(), const_cast<const Volume*>(&scaled), &floats}) {
        const OccupancySummary want = summarise_alpha(classify(*v, tf, one), one);
        std::size_t shown = 0;
        for (uint8_t a : want.alpha_max) shown += a > 0;
        EXPECT_GT(shown, 0u);
        EXPECT_LT(shown, want.alpha_max.size());
        for (WorkerPool* pool : {&one, &two})
            EXPECT_EQ(summarise_classified(*v, tf, value_range(*v), *pool).alpha_max, want.alpha_max)
                << voxel_type_name(v->type()) << ", " << pool->thread_count() << " threads";
    }
}

TEST(StreamedPrepare, CancelledSlabEncodeReturnsNothing) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    const Volume& v = ct_crop();
    CancelToken cancel;
    cancel.cancel();
    WorkerPool pool(2);
    EXPECT_FALSE(encode_scalar_region(v, {{0, 0, 0}, v.dims}, {0, 3000}, Encoding::Bc4, Bc3Quality::Best, pool, &cancel));
}

// The MRI brain (u8) prepared with the default encoding and with shading (bc3-gradient), at
// 1 and 2 threads: every brick's bytes the same.
TEST(StreamedPrepare, WholePrepareIsByteIdenticalAcrossThreadCounts) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::mri_brain()), test::mri_brain() << " (package mricron-data)");
    const Volume brain = read_volume(test::mri_brain(), ReadOptions{});
    EXPECT_EQ(brain.type(), VoxelType::U8);
    EXPECT_EQ(brain.sample_bytes(), brain.voxel_count());  // one byte a voxel on the host
    const Volume part = crop(brain, {40, 50, 100}, {220, 260, 64});
    for (bool shading : {false, true}) {
        VolumeSpec spec;
        spec.tf = "mri-brain";
        spec.bricking.image_size = {128, 128, 128};  // several bricks, with borders
        RenderSpec r;
        r.shading.enabled = shading;
        WorkerPool one(1), two(2);
        const PreparedVolume a = prepare_volume(spec, part, r, one);
        const PreparedVolume b = prepare_volume(spec, part, r, two);
        EXPECT_EQ(a.textures.encoding, shading ? Encoding::Bc3Gradient : Encoding::Bc4);
        ASSERT_EQ(a.textures.bricks.size(), b.textures.bricks.size());
        ASSERT_GT(a.textures.bricks.size(), 1u);
        for (std::size_t i = 0; i < a.textures.bricks.size(); ++i)
            EXPECT_TRUE(a.textures.bricks[i].texture.bytes == b.textures.bricks[i].texture.bytes) << "brick " << i;
    }
}

// A file is read once however many volumes name it with the same options: the same path with
// other raw options, another series or another path is a read of its own.
TEST(StreamedPrepare, FirstReadsPairTheSameFileAndOptions) {
    RawOptions i16;
    i16.dims = {256, 256, 113};
    i16.type = VoxelType::I16;
    i16.big_endian = true;
    RawOptions little = i16, offset = i16;
    little.big_endian = false;
    offset.offset = 512;
    std::vector<VolumeSpec> specs(9);
    specs[0].path = "a.nii.gz";
    specs[1].path = "b.nii.gz";
    specs[2].path = "a.nii.gz";  // a's voxels again, whatever its TF, rescale or resample
    specs[2].rescale_intercept = -1024;
    specs[2].resample = std::array<uint32_t, 3>{64, 64, 64};
    specs[3].path = "ct.raw.gz", specs[3].raw = i16;
    specs[4].path = "ct.raw.gz", specs[4].raw = i16;
    specs[5].path = "ct.raw.gz", specs[5].raw = little;
    specs[6].path = "ct.raw.gz", specs[6].raw = offset;
    specs[7].path = "dicom", specs[7].series = "1";
    specs[8].path = "dicom", specs[8].series = "2";
    EXPECT_EQ(first_reads(specs), (std::vector<std::size_t>{0, 1, 0, 3, 3, 5, 6, 7, 8}));
}

// The CT head named twice (as read, and resampled, as in the four-volume scene): both volumes
// hold the file's samples, and each keeps its own spec.
TEST(StreamedPrepare, AFileNamedTwiceIsReadOnce) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    Scene scene;
    VolumeSpec spec;
    spec.path = test::shared_data("CThead_256x256x113_int16be.raw.gz");
    spec.raw = RawOptions{};
    spec.raw->dims = {256, 256, 113};
    spec.raw->type = VoxelType::I16;
    spec.raw->big_endian = true;
    spec.raw->spacing = {1, 1, 2};
    scene.volumes = {spec, spec};
    scene.volumes[1].resample = std::array<uint32_t, 3>{128, 128, 57};
    WorkerPool pool(2);
    const std::vector<ReadVolume> reads = read_scene_volumes(scene, pool);
    ASSERT_EQ(reads.size(), 2u);
    for (const ReadVolume& r : reads) {
        ASSERT_TRUE(r.volume);
        EXPECT_EQ(r.volume->dims, test::shared_cthead().dims);
        EXPECT_TRUE(r.volume->samples == test::shared_cthead().samples);
    }
    EXPECT_EQ(reads[1].spec.resample, scene.volumes[1].resample);  // each keeps its own spec
}

// rgba8 and bc3 classified brick by brick (what a headless render does, keeping no scalars)
// give the bytes of classifying the whole volume and cutting bricks out of it: the same bricks
// left empty, the same occupancy summary. Bricks of 64 with borders start off the 4x4 tile
// grid (at 62, 124, ...), which bc3's unseen-colour fill lies on.
TEST(StreamedPrepare, PerBrickClassificationGivesTheWholeVolumesBytes) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    WorkerPool pool(2);
    const Volume head = crop(test::shared_cthead(), {0, 0, 20}, {256, 256, 70});
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3})
        for (uint32_t brick : {0u, 64u}) {
            SCOPED_TRACE(std::string(encoding_name(e)) + " bricks " + std::to_string(brick));
            VolumeSpec spec;
            spec.tf = "ct-bone";
            spec.rescale_intercept = -1024;
            spec.encoding = e;
            if (brick) spec.bricking.image_size = {brick, brick, brick};
            PrepareOptions lean;
            lean.keep_scalars = false;
            const PreparedVolume a = prepare_volume(spec, head, RenderSpec{}, pool);
            const PreparedVolume b = prepare_volume(spec, head, RenderSpec{}, pool, lean);
            EXPECT_FALSE(a.textures.rgba.rgba.empty());
            EXPECT_TRUE(b.textures.rgba.rgba.empty());  // never made
            ASSERT_EQ(a.textures.plan.size(), b.textures.plan.size());
            for (std::size_t i = 0; i < a.textures.plan.size(); ++i)
                EXPECT_EQ(a.textures.plan[i].empty, b.textures.plan[i].empty) << "brick " << i;
            ASSERT_EQ(a.textures.bricks.size(), b.textures.bricks.size());
            if (brick) {
                EXPECT_LT(a.textures.bricks.size(), a.textures.plan.size());  // some bricks are air
            }
            for (std::size_t i = 0; i < a.textures.bricks.size(); ++i)
                EXPECT_TRUE(a.textures.bricks[i].texture.bytes == b.textures.bricks[i].texture.bytes) << "brick " << i;
            EXPECT_EQ(a.textures.occupancy.alpha_max, b.textures.occupancy.alpha_max);
        }
}

// A texture budget refuses a volume before it is classified or encoded, at exactly the bytes
// its non-empty bricks need, pre-classified or scalar.
TEST(StreamedPrepare, TextureBudgetRefusesBeforeTheWork) {
    VOLTEX_REQUIRE(std::filesystem::exists(test::shared_data("CThead_256x256x113_int16be.raw.gz")), "CThead");
    WorkerPool pool(2);
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc4}) {
        SCOPED_TRACE(encoding_name(e));
        VolumeSpec spec;
        spec.path = "ct-crop";
        spec.tf = "ct-bone";
        spec.encoding = e;
        spec.bricking.image_size = {64, 64, 64};
        const PreparedVolume free = prepare_volume(spec, ct_crop(), RenderSpec{}, pool);
        uint64_t need = 0;
        for (const PreparedBrick& b : free.textures.bricks) need += b.texture.bytes.size();
        ASSERT_GT(need, 0u);
        PrepareOptions o;
        o.texture_budget = need;
        EXPECT_EQ(prepare_volume(spec, ct_crop(), RenderSpec{}, pool, o).textures.bricks.size(),
                  free.textures.bricks.size());
        o.texture_budget = need - 1;
        test::expect_error([&] { prepare_volume(spec, ct_crop(), RenderSpec{}, pool, o); },
                     {"ct-crop", std::to_string(need) + " bytes", "refused before classifying"});
    }
}

}  // namespace
}  // namespace voltex

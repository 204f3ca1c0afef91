// BC3 on the GPU: the device decodes our blocks as our decoder does, BC3 renders stay close
// to RGBA8 renders, KTX2 volumes load into scenes, and the encoded-texture cache works.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <gtest/gtest.h>

#include "codec/ktx2.h"
#include "codec/texture_cache.h"
#include "classify/scalar_fields.h"
#include "gpu/streamed_upload.h"
#include "gpu/texel_probe.h"
#include "gpu/texture_upload.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "scene/slab_encoding.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "volume/phantoms.h"
#include "volume/nrrd_writer.h"

using namespace voltex;
using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

// A classified phantom with transparent, constant and varying blocks, and dims that are
// not multiples of 4.
RgbaVolume test_texels(std::array<uint32_t, 3> dims) {
    RgbaVolume v;
    v.dims = dims;
    v.rgba.resize(4 * v.voxel_count());
    for (uint32_t z = 0; z < dims[2]; ++z)
        for (uint32_t y = 0; y < dims[1]; ++y)
            for (uint32_t x = 0; x < dims[0]; ++x) {
                uint8_t* t = &v.rgba[4 * ((std::size_t(z) * dims[1] + y) * dims[0] + x)];
                uint8_t a = x < 8 ? 0 : uint8_t((x * 7 + y * 3 + z * 11) % 256);
                t[3] = a;
                t[0] = uint8_t(a * ((x * 5) % 256) / 255);
                t[1] = uint8_t(a * ((y * 9) % 256) / 255);
                t[2] = uint8_t(a / 2);
            }
    return v;
}

}  // namespace

// The GPU (lavapipe here, any driver elsewhere) returns, for every texel of an uploaded BC3
// image, the value our CPU decoder gives. Tolerance: 1/255 per channel — the spec allows
// decoders to round the 1/3 and 2/3 colour and 1/7 alpha interpolants differently; lavapipe
// has matched exactly in our runs (the test prints the largest difference).
TEST(Bc3Gpu, DeviceDecodesWhatWeDecode) {
    auto ctx = make_context();
    WorkerPool pool;
    for (std::array<uint32_t, 3> dims : {std::array<uint32_t, 3>{37, 29, 5}, {64, 16, 3}, {1, 1, 1}}) {
        RgbaVolume src = test_texels(dims);
        EncodedTexture tex = *encode_texture(src, Encoding::Bc3, Bc3Quality::Balanced, pool);
        RgbaVolume cpu = decode_texture(tex, pool);
        GpuImage img = upload_volume_texture(*ctx, tex, "probe");
        std::vector<float> gpu = fetch_texels(*ctx, img);
        ASSERT_EQ(gpu.size(), cpu.rgba.size());
        double worst = 0;
        for (std::size_t i = 0; i < gpu.size(); ++i) worst = std::max(worst, std::abs(gpu[i] * 255.0 - cpu.rgba[i]));
        std::cout << dims[0] << "x" << dims[1] << "x" << dims[2] << ": largest GPU-CPU difference " << worst << "/255\n";
        EXPECT_LE(worst, 1.0 + 1e-3);
    }
    expect_no_validation_messages(*ctx);
}

// Textures uploaded together through a staging ring whose slots hold two or three z slices
// (many slabs, each slot reused while the device may still copy the other) read back exactly
// what each gives uploaded alone in one slab: no slab lost, overwritten or out of place.
TEST(Bc3Gpu, StagingRingSlabsLandWhereTheyBelong) {
    auto ctx = make_context();
    WorkerPool pool;
    const RgbaVolume a = test_texels({37, 29, 11}), b = test_texels({20, 12, 7});
    const EncodedTexture ta = *encode_texture(a, Encoding::Bc3, Bc3Quality::Fast, pool);
    const EncodedTexture tb = *encode_texture(b, Encoding::Rgba8, Bc3Quality::Fast, pool);
    const VkDeviceSize slice_a = encoded_size(Encoding::Bc3, {37, 29, 1});
    const std::vector<GpuImage> ring = upload_volume_textures(*ctx, {{&ta, "ring a"}, {&tb, "ring b"}}, 5 * slice_a, 2);
    ASSERT_EQ(ring.size(), 2u);
    const GpuImage alone_a = upload_volume_texture(*ctx, ta, "alone a"), alone_b = upload_volume_texture(*ctx, tb, "alone b");
    EXPECT_EQ(fetch_texels(*ctx, ring[0]), fetch_texels(*ctx, alone_a));
    EXPECT_EQ(fetch_texels(*ctx, ring[1]), fetch_texels(*ctx, alone_b));
    const std::vector<float> rgba = fetch_texels(*ctx, ring[1]);
    ASSERT_EQ(rgba.size(), b.rgba.size());
    for (std::size_t i = 0; i < rgba.size(); ++i) ASSERT_EQ(std::lround(rgba[i] * 255.0f), b.rgba[i]) << "texel value " << i;
    expect_no_validation_messages(*ctx);
}

// The default scene in BC3 against the same scene in RGBA8. Bound: PSNR >= 27 dB and a mean
// signed difference no darker than -8/255 per channel (measured 29.0 dB, -5.7/255 on red with
// the balanced encoder). The error is mostly a bias, not noise: the skin is classified with
// alpha 2/255 to 3/255, so its premultiplied colours are 0..3/255, where RGB565 endpoints
// (red and blue steps of 8.2/255, interpolants at 2.7 and 5.5) round most of them down, and
// the ~100 samples a ray composites add the bias up. See docs/tradeoff.md.
// Textures streamed slab by slab as they are encoded (a headless render's path) read back
// exactly what the same textures give encoded on the host and uploaded whole: six slabs of
// two slices (one short) per texture, through a ring of two slots, for a scalar, a gradient
// and a classified encoding; a dropped texture leaves no image behind.
TEST(Bc3Gpu, StreamedSlabsLandWhereTheyBelong) {
    auto ctx = make_context();
    WorkerPool pool(2);
    const Volume v = make_shepp_logan_3d(30);
    const Region r{{3, 1, 2}, {23, 26, 11}};
    const std::size_t slab = std::size_t(23) * 26 * 2;
    const ValueRange range = value_range(v);
    const ScalarWindow w{range.min, range.max};
    const TransferFunction tf = parse_transfer_function(
        R"({"space": "normalized", "color": [[0, 1, 0.5, 0.2], [1, 0.2, 0.6, 1]], "opacity": [[0, 0], [0.1, 0], [1, 0.8]]})",
        "streamed.json");
    const double scale = gradient_scale(v, range);
    StreamedUpload streamed(*ctx);
    for (Encoding e : {Encoding::Bc4, Encoding::Bc3Gradient, Encoding::Bc3, Encoding::Rgba8}) {
        SCOPED_TRACE(encoding_name(e));
        auto encode = [&](TextureSink* sink, std::size_t slab_voxels) {
            if (e == Encoding::Bc4)
                return encode_scalar_region(v, r, w, e, Bc3Quality::Fast, pool, nullptr, {}, sink, "streamed", slab_voxels);
            if (e == Encoding::Bc3Gradient)
                return encode_gradient_region(v, r, w, range, scale, Bc3Quality::Fast, pool, nullptr, {}, sink,
                                              "streamed", slab_voxels);
            return encode_classified_region(v, r, tf, range, e, Bc3Quality::Fast, pool, nullptr, nullptr, {}, sink,
                                            "streamed", slab_voxels);
        };
        const std::optional<EncodedTexture> host = encode(nullptr, kSlabVoxels);
        ASSERT_TRUE(host);
        // A texture dropped halfway through the ring first: its image must not be the one taken.
        ASSERT_TRUE(encode(&streamed, slab));
        streamed.drop();
        const std::optional<EncodedTexture> t = encode(&streamed, slab);
        ASSERT_TRUE(t);
        EXPECT_TRUE(t->bytes.empty()) << "a streamed texture keeps no host bytes";
        streamed.end();
        ASSERT_EQ(streamed.ready(), 1u);
        const GpuImage image = streamed.take();
        EXPECT_EQ(fetch_texels(*ctx, image), fetch_texels(*ctx, upload_volume_texture(*ctx, *host, "whole")));
    }
    EXPECT_EQ(streamed.ready(), 0u);
}

// A streamed encode cancelled midway (after three of six slabs went to the device) frees its
// image at once: no volume texture is left on the device, only the ring's staging, which goes
// with the upload.
TEST(Bc3Gpu, CancelledStreamedEncodeLeavesNoImage) {
    auto ctx = make_context();
    WorkerPool pool(2);
    const Volume v = make_shepp_logan_3d(24);
    const ValueRange range = value_range(v);
    {
        StreamedUpload streamed(*ctx);
        CancelToken cancel;
        std::size_t last = 0;
        const ProgressFn progress = [&](std::size_t done, std::size_t total) {
            last = done;
            if (done * 2 >= total) cancel.cancel();  // thousandths of slices: half the texture
        };
        EXPECT_FALSE(encode_scalar_region(v, {{0, 0, 0}, v.dims}, {range.min, range.max}, Encoding::Bc4,
                                          Bc3Quality::Fast, pool, &cancel, progress, &streamed, "cancelled",
                                          std::size_t(24) * 24 * 4));
        EXPECT_GE(last, 12000u) << "cancelled before half the slabs were streamed";
        EXPECT_EQ(streamed.ready(), 0u);
        EXPECT_EQ(ctx->ledger().total(MemoryKind::VolumeTexture), 0u) << "the cancelled texture's image is still held";
        EXPECT_GT(ctx->ledger().total(MemoryKind::Staging), 0u);
    }
    EXPECT_EQ(ctx->ledger().total(), 0u);
}

TEST(Bc3Gpu, Bc3RenderOfDefaultSceneIsCloseToRgba8) {
    auto ctx = make_context();
    Scene scene = default_scene();
    scene.render.width = scene.render.height = 256;
    WorkerPool pool;
    for (auto& v : scene.volumes) v.encoding = Encoding::Bc3;
    Scene rgba_scene = scene;
    for (auto& v : rgba_scene.volumes) v.encoding = Encoding::Rgba8;
    auto bc3 = render_headless(*ctx, prepare_scene(scene, pool), pool);
    auto rgba = render_headless(*ctx, prepare_scene(rgba_scene, pool), pool);
    ImageDiff d = compare_images(bc3.picture, rgba.picture);
    std::cout << "default scene, BC3 vs RGBA8: PSNR " << d.psnr << " dB, SSIM " << d.ssim << ", max " << d.max_abs
              << "\n";
    EXPECT_GE(d.psnr, 27.0);
    for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (std::size_t i = c; i < bc3.picture.rgba.size(); i += 4)
            sum += double(bc3.picture.rgba[i]) - double(rgba.picture.rgba[i]);
        double mean = sum / double(bc3.picture.rgba.size() / 4);
        std::cout << "  mean signed difference, channel " << c << ": " << mean << "/255\n";
        EXPECT_GT(mean, -8.0) << "channel " << c;
    }
    EXPECT_EQ(rgba.texture_bytes, 4 * bc3.texture_bytes);
    expect_no_validation_messages(*ctx);
}

// A KTX2 file as `voltex compress` writes it renders exactly as the volume it came from:
// pre-classified (bc3) and scalar (bc4, the scene's TF applied to it over the stored window).
TEST(Bc3Gpu, Ktx2VolumeInASceneRendersLikeItsSource) {
    auto ctx = make_context();
    WorkerPool pool;
    for (Encoding e : {Encoding::Bc3, Encoding::Bc4}) {
        Scene scene = default_scene();
        scene.render.width = scene.render.height = 128;
        scene.volumes[0].encoding = e;
        // Whole bricks on both sides: a scalar KTX2 has no voxels to find empty cells in, and
        // the polygons of other cells rasterise a few edge pixels differently.
        scene.render.occupancy_cell = 0;
        PreparedScene from_file = prepare_scene(scene, pool);
        const PreparedVolume& v = from_file.volumes[0];
        std::string ktx = output_dir() + "/head-" + encoding_name(e) + ".ktx2";
        char spacing[64], window[64], range[64];
        std::snprintf(spacing, sizeof spacing, "%g,%g,%g", v.spacing[0], v.spacing[1], v.spacing[2]);
        std::snprintf(window, sizeof window, "%.17g,%.17g", v.textures.window.lo, v.textures.window.hi);
        std::snprintf(range, sizeof range, "%.17g,%.17g", double(v.range.min), double(v.range.max));
        std::map<std::string, std::string> kv = {{"voltex.spacing", spacing}, {"voltex.quality", "balanced"}};
        if (is_scalar(e)) kv["voltex.window"] = window, kv["voltex.range"] = range;
        write_ktx2(v.textures.bricks[0].texture, ktx, kv);
        Scene k = scene;
        k.volumes[0].path = ktx;
        PreparedScene from_ktx = prepare_scene(k, pool);
        ASSERT_EQ(from_ktx.volumes[0].textures.bricks.size(), 1u) << encoding_name(e);
        EXPECT_EQ(from_ktx.volumes[0].textures.encoding, e);
        EXPECT_EQ(from_ktx.volumes[0].textures.bricks[0].texture.bytes, v.textures.bricks[0].texture.bytes);
        auto a = render_headless(*ctx, from_file, pool), b = render_headless(*ctx, from_ktx, pool);
        EXPECT_EQ(compare_images(a.picture, b.picture).max_abs, 0.0) << encoding_name(e);
    }
    expect_no_validation_messages(*ctx);
}

// The cache skips encoding on a second run, and rebuilds a corrupt entry instead of using it.
TEST(TextureCache, HitsAndRebuildsCorruptEntries) {
    WorkerPool pool;
    std::string dir = output_dir() + "/cache";
    fs::remove_all(dir);
    Scene scene = default_scene();
    PrepareOptions po;
    po.cache_dir = dir;
    PreparedScene first = prepare_scene(scene, pool, po);
    EXPECT_EQ(first.volumes[0].textures.cache_hits, 0u);
    PreparedScene second = prepare_scene(scene, pool, po);
    EXPECT_EQ(second.volumes[0].textures.cache_hits, 1u);
    EXPECT_EQ(second.volumes[0].textures.bricks[0].texture.bytes, first.volumes[0].textures.bricks[0].texture.bytes);
    // Another quality is another entry.
    Scene fast = scene;
    fast.volumes[0].quality = Bc3Quality::Fast;
    EXPECT_EQ(prepare_scene(fast, pool, po).volumes[0].textures.cache_hits, 0u);
    // Flip bytes inside the payload of every entry: each must be detected and rebuilt.
    for (auto& e : fs::directory_iterator(dir)) {
        std::fstream f(e.path(), std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(std::streamoff(fs::file_size(e.path()) - 100));
        f.write("corrupt!", 8);
    }
    PreparedScene third = prepare_scene(scene, pool, po);
    EXPECT_EQ(third.volumes[0].textures.cache_hits, 0u);
    EXPECT_EQ(third.volumes[0].textures.bricks[0].texture.bytes, first.volumes[0].textures.bricks[0].texture.bytes);
    EXPECT_EQ(prepare_scene(scene, pool, po).volumes[0].textures.cache_hits, 1u);  // rebuilt entry is good
}

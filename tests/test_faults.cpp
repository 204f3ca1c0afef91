// Faults end cleanly (issue 16): every device allocation, staging upload and queue submission
// of a bricked two-volume render is made to fail in turn, and each failure must give one
// error line naming what failed and how much was asked, leave no device memory in the ledger,
// no Vulkan object alive at vkDestroyDevice and no validation message. Through the CLI the
// same faults must also leave the output file as it was, and so must a disk that fills up.
#include <algorithm>
#include <fstream>
#include <iostream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "gpu/gpu_resources.h"
#include "scene/gpu_scene.h"
#include "scene_support.h"
#include "test_support.h"

// The leak test below leaks a buffer on purpose; LeakSanitizer (the sanitizer build) is told
// not to count what the driver allocates for it.
#ifdef VOLTEX_ASAN
#include <sanitizer/lsan_interface.h>
#endif
#include "gpu/streamed_upload.h"
#include "util/png_io.h"
#include "volume/phantoms.h"

using namespace voltex;
using namespace voltex::test;

namespace {

// Two volumes in two encodings, the first in four bricks of which the shells leave some
// empty, the second a scalar texture with its TF in the shader (pre-integration tables).
PreparedScene two_volume_scene(WorkerPool& pool, const PrepareOptions& options = {}) {
    VolumeSpec a, b;
    a.tf = write_tf("shells", R"({"space": "normalized", "color": [[0, 1, 0.6, 0.2], [1, 0.3, 0.6, 1]],
        "opacity": [[0, 0], [0.2, 0], [0.3, 0.1], [1, 0.3]]})");
    a.encoding = Encoding::Bc3;
    a.bricking.division = {2, 2, 1};
    b.tf = write_tf("phantom", R"({"space": "normalized", "color": [[0, 0.2, 0.4, 1], [1, 1, 1, 1]],
        "opacity": [[0, 0], [0.05, 0], [0.2, 0.06], [1, 0.3]]})");
    b.encoding = Encoding::Bc4;
    b.translate = {10, 4, 0};
    RenderSpec r;
    r.width = r.height = 40;
    r.spacing = 1;
    CameraParams cam;
    cam.azimuth_deg = 20;
    std::vector<std::pair<VolumeSpec, Volume>> vols;
    vols.emplace_back(a, make_spherical_shells(24, 2));
    vols.emplace_back(b, make_shepp_logan_3d(20));
    return scene_of(std::move(vols), cam, r, pool, options);
}

struct Outcome {
    std::string error;                  // empty: the render succeeded
    std::size_t ledger_entries_after = 0;  // device memory still held once the render returned
    std::vector<std::string> messages;  // validation, including those at vkDestroyDevice
    uint64_t calls[kFaultPointCount] = {0, 0, 0};
};

// `scene` rendered; or, without one, the two-volume scene prepared as a headless render
// prepares it, textures streamed to the device as they are encoded.
Outcome render_with(const FaultPlan& plan, const PreparedScene* scene, WorkerPool& pool, Rgba8Image* picture = nullptr) {
    Outcome out;
    auto log = std::make_shared<ValidationLog>(false);
    {
        ContextOptions o;
        o.validation = true;
        o.validation_log = log;
        o.faults = plan;
        VulkanContext ctx(o);
        try {
            if (scene) {
                HeadlessResult r = render_headless(ctx, *scene, pool);
                if (picture) *picture = std::move(r.picture);
            } else {
                StreamedUpload streamed(ctx);
                PrepareOptions po;
                po.keep_scalars = false;
                po.sink = &streamed;
                const PreparedScene prepared = two_volume_scene(pool, po);
                for (const PreparedVolume& v : prepared.volumes)
                    for (const PreparedBrick& b : v.textures.bricks)
                        if (!b.texture.bytes.empty()) throw Error("a streamed brick kept its bytes on the host");
                HeadlessResult r = render_headless(ctx, prepared, pool, &streamed);
                if (picture) *picture = std::move(r.picture);
            }
        } catch (const Error& e) {
            out.error = e.what();
        }
        out.ledger_entries_after = ctx.ledger().entries().size();
        for (std::size_t p = 0; p < kFaultPointCount; ++p) out.calls[p] = ctx.fault_counts().calls(FaultPoint(p));
    }
    out.messages = log->messages();
    return out;
}

std::string first(const std::vector<std::string>& v) { return v.empty() ? "" : v.front(); }

}  // namespace

// The leak check below relies on the layer reporting objects alive at vkDestroyDevice into a
// log that outlives the context: a buffer left undestroyed must be reported.
TEST(Faults, ObjectLeftAliveIsReportedAtDeviceDestruction) {
    auto log = std::make_shared<ValidationLog>(false);
    {
        ContextOptions o;
        o.validation = true;
        o.validation_log = log;
        VulkanContext ctx(o);
        VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        bi.size = 256;
        bi.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
        VkBuffer leaked = VK_NULL_HANDLE;
#ifdef VOLTEX_ASAN
        __lsan_disable();
#endif
        const VkResult made = vkCreateBuffer(ctx.device(), &bi, nullptr, &leaked);
#ifdef VOLTEX_ASAN
        __lsan_enable();
#endif
        ASSERT_EQ(made, VK_SUCCESS);
        EXPECT_EQ(log->count(), 0u);
    }
    EXPECT_GE(log->count(), 1u) << "a VkBuffer alive at vkDestroyDevice went unreported";
}

TEST(Faults, ParsesPlansAndRefusesNonsense) {
    FaultPlan p = parse_fault_plan("allocation=3,submission=12", "VOLTEX_FAULT");
    EXPECT_EQ(p.at(FaultPoint::Allocation), 3u);
    EXPECT_EQ(p.at(FaultPoint::Upload), 0u);
    EXPECT_EQ(p.at(FaultPoint::Submission), 12u);
    expect_error([] { parse_fault_plan("alloc=3", "VOLTEX_FAULT"); }, {"VOLTEX_FAULT", "alloc=3"});
    expect_error([] { parse_fault_plan("upload=0", "VOLTEX_FAULT"); }, {"VOLTEX_FAULT", "upload=0"});
    expect_error([] { parse_fault_plan("upload=2x", "VOLTEX_FAULT"); }, {"VOLTEX_FAULT", "upload=2x"});
}

// Every N from 1 to the number of calls a clean render makes, at each of the three points.
TEST(Faults, EveryAllocationUploadAndSubmissionOfABrickedRenderEndsCleanly) {
    WorkerPool pool(2);
    const PreparedScene scene = two_volume_scene(pool);
    ASSERT_EQ(scene.volumes[0].textures.plan.size(), 4u);

    const Outcome clean = render_with({}, &scene, pool);
    ASSERT_TRUE(clean.error.empty()) << clean.error;
    EXPECT_TRUE(clean.messages.empty()) << first(clean.messages);
    EXPECT_EQ(clean.ledger_entries_after, 0u);
    // At least a texture per brick drawn, a staging slot per volume (its upload's ring: two
    // where its bricks take more than one slab), and the TF tables of each volume.
    const std::size_t bricks = scene.volumes[0].textures.bricks.size() + scene.volumes[1].textures.bricks.size();
    EXPECT_GE(clean.calls[0], bricks + 2 * scene.volumes.size() + 8);
    EXPECT_GE(clean.calls[1], bricks + 2);
    EXPECT_GE(clean.calls[2], bricks + 3);
    std::cout << "a clean render: " << clean.calls[0] << " allocations, " << clean.calls[1] << " uploads, "
              << clean.calls[2] << " submissions\n";

    struct Expect {
        FaultPoint point;
        std::vector<std::string> words;  // in the error, beside "injected fault"
    };
    for (const Expect& e : {Expect{FaultPoint::Allocation, {"allocating ", " bytes for ", "VK_ERROR_OUT_OF_DEVICE_MEMORY"}},
                            Expect{FaultPoint::Upload, {"uploading ", " bytes to ", "VK_ERROR_OUT_OF_DEVICE_MEMORY"}},
                            Expect{FaultPoint::Submission, {"submitting the ", "VK_ERROR_DEVICE_LOST"}}}) {
        const uint64_t total = clean.calls[std::size_t(e.point)];
        for (uint64_t n = 1; n <= total; ++n) {
            SCOPED_TRACE(std::string(fault_point_name(e.point)) + " " + std::to_string(n) + " of " +
                         std::to_string(total));
            FaultPlan plan;
            plan.at(e.point) = n;
            const Outcome o = render_with(plan, &scene, pool);
            ASSERT_FALSE(o.error.empty()) << "the render went on past the failed call";
            EXPECT_NE(o.error.find("injected fault"), std::string::npos) << o.error;
            for (const auto& w : e.words) EXPECT_NE(o.error.find(w), std::string::npos) << o.error;
            EXPECT_EQ(o.error.find('\n'), std::string::npos) << o.error;
            EXPECT_EQ(o.ledger_entries_after, 0u) << "device memory held after the failed render";
            EXPECT_TRUE(o.messages.empty()) << o.messages.size() << " validation message(s): " << first(o.messages);
            // Nothing past the failed call at the failing point.
            EXPECT_EQ(o.calls[std::size_t(e.point)], n);
        }
    }
}

// The same for a render whose textures stream to the device while they are encoded: every
// failure there (an image made before its texture is encoded, a staging slot acquired or a
// copy submitted between two slabs) ends with nothing held; and the clean render draws the
// pixels of the one that uploads host textures.
TEST(Faults, EveryFaultOfAStreamedRenderEndsCleanly) {
    WorkerPool pool(2);
    PrepareOptions host;
    host.keep_scalars = false;  // the same per-brick classification, bytes kept on the host
    const PreparedScene scene = two_volume_scene(pool, host);
    Rgba8Image uploaded, streamed;
    ASSERT_TRUE(render_with({}, &scene, pool, &uploaded).error.empty());
    const Outcome clean = render_with({}, nullptr, pool, &streamed);
    ASSERT_TRUE(clean.error.empty()) << clean.error;
    EXPECT_TRUE(clean.messages.empty()) << first(clean.messages);
    EXPECT_EQ(clean.ledger_entries_after, 0u);
    EXPECT_TRUE(streamed.rgba == uploaded.rgba) << "streaming changed the picture";
    for (FaultPoint point : {FaultPoint::Allocation, FaultPoint::Upload, FaultPoint::Submission}) {
        const uint64_t total = clean.calls[std::size_t(point)];
        EXPECT_GE(total, 3u);
        for (uint64_t n = 1; n <= total; ++n) {
            SCOPED_TRACE(std::string(fault_point_name(point)) + " " + std::to_string(n) + " of " + std::to_string(total));
            FaultPlan plan;
            plan.at(point) = n;
            const Outcome o = render_with(plan, nullptr, pool);
            ASSERT_FALSE(o.error.empty()) << "the render went on past the failed call";
            EXPECT_NE(o.error.find("injected fault"), std::string::npos) << o.error;
            EXPECT_EQ(o.error.find('\n'), std::string::npos) << o.error;
            EXPECT_EQ(o.ledger_entries_after, 0u) << "device memory held after the failed render";
            EXPECT_TRUE(o.messages.empty()) << o.messages.size() << " validation message(s): " << first(o.messages);
            EXPECT_EQ(o.calls[std::size_t(point)], n);
        }
    }
}

namespace {

// A scene file of the CT head asset twice, bricked and scalar, for the CLI checks.
std::string cli_scene(const TempDir& dir) {
    const std::string path = dir.file("two.json");
    std::ofstream(path) << R"({"volumes": [
        {"path": ")" << source_dir() << R"(/assets/volumes/cthead_128x128x113.nrrd", "tf": "ct-bone",
         "rescale": [1, -1024], "encoding": "bc3", "bricks": {"size": [64, 64, 64]}},
        {"path": ")" << source_dir() << R"(/assets/volumes/cthead_128x128x113.nrrd", "tf": "ct-bone",
         "rescale": [1, -1024], "encoding": "bc4", "translate": [140, 0, 0]}],
      "image": {"width": 48, "height": 48}, "render": {"spacing": 2}})";
    return path;
}

void expect_kept(const std::string& path, const std::string& content) {
    std::ifstream in(path, std::ios::binary);
    const std::string now((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(now, content) << path << " was replaced";
}

void expect_no_temporaries(const TempDir& dir) {
    for (const auto& e : std::filesystem::directory_iterator(dir.path))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace

TEST(Faults, CliFaultsGiveOneLineAndKeepTheOutput) {
    TempDir dir;
    const std::string scene = cli_scene(dir), out = dir.file("existing.png");
    const std::string before = "an earlier render";
    for (const std::string fault : {"allocation=5", "upload=2", "submission=3"}) {
        SCOPED_TRACE(fault);
        std::ofstream(out, std::ios::binary) << before;
        CommandRun r = run_command("VOLTEX_FAULT=" + fault + " VOLTEX_VALIDATION=1 " + std::string(VOLTEX_CLI) +
                                   " render " + scene + " -o " + out + " --quiet");
        EXPECT_NE(r.status, 0) << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
        EXPECT_EQ(r.out.rfind("voltex: Vulkan: ", 0), 0u) << r.out;
        EXPECT_NE(r.out.find("injected fault"), std::string::npos) << r.out;
        EXPECT_EQ(r.out.find("validation"), std::string::npos) << r.out;
        expect_kept(out, before);
    }
    expect_no_temporaries(dir);
    // A plan that makes no sense is refused by name.
    CommandRun bad = run_command("VOLTEX_FAULT=everything " + std::string(VOLTEX_CLI) + " render " + scene + " -o " +
                                 out + " --quiet");
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.out.find("VOLTEX_FAULT"), std::string::npos) << bad.out;
    // Without a fault the same command writes the image: the faults above were the only cause.
    CommandRun good = run_command(std::string(VOLTEX_CLI) + " render " + scene + " -o " + out + " --quiet");
    EXPECT_EQ(good.status, 0) << good.out;
    EXPECT_EQ(read_png_rgba8(out).width, 48u);
}

// A disk that fills up while the PNG is written: a file-size limit makes the write fail the
// way a full disk does (EFBIG in place of ENOSPC; SIGXFSZ ignored so that write returns).
TEST(Faults, FullDiskNamesThePathAndKeepsTheOldFile) {
    TempDir dir;
    const std::string scene = cli_scene(dir), out = dir.file("existing.png");
    const std::string before(200, 'x');  // below the limit, so writing it here succeeds
    std::ofstream(out, std::ios::binary) << before;
    CommandRun r = run_command("sh -c \"trap '' XFSZ; ulimit -f 1; exec " + std::string(VOLTEX_CLI) + " render " +
                               scene + " -o " + out + " --quiet\"");
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find(out), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("write failed"), std::string::npos) << r.out;
    expect_kept(out, before);
    expect_no_temporaries(dir);
}

// A folder the user cannot write to. Root writes anywhere, so as root the command runs as
// nobody (setpriv), for whom the test's folder (root's, mode 755) is read-only.
TEST(Faults, ReadOnlyFolderNamesThePathAndKeepsTheOldFile) {
    TempDir dir;
    const std::string scene = cli_scene(dir), out = dir.file("existing.png");
    std::ofstream(out, std::ios::binary) << "an earlier render";
    namespace fs = std::filesystem;
    std::string as_user;
    if (geteuid() == 0) {
        as_user = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
        fs::permissions(dir.path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                      fs::perms::others_read | fs::perms::others_exec);
        if (run_command(as_user + VOLTEX_CLI + " --version").status != 0)
            GTEST_SKIP() << "running as root, and nobody cannot run " << VOLTEX_CLI << " here";
    } else {
        fs::permissions(dir.path, fs::perms::owner_read | fs::perms::owner_exec);
    }
    CommandRun r = run_command(as_user + VOLTEX_CLI + " render " + scene + " -o " + out + " --quiet");
    fs::permissions(dir.path, fs::perms::owner_all);
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_NE(r.out.find(out), std::string::npos) << r.out;
    expect_kept(out, "an earlier render");
}

// The command-line contract: exit status, one-line errors naming the file or option, and
// outputs that are only ever replaced whole.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

CommandRun run_cli(const std::string& args) { return run_command(std::string(VOLTEX_CLI) + " " + args); }

std::string temp_file(const std::string& name, const std::string& content) {
    std::string path = output_dir() + "/" + name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
}

// A user-facing error: non-zero exit, exactly one line, prefixed "voltex:", naming `what`.
void expect_one_line_error(const CommandRun& r, const std::string& what) {
    EXPECT_NE(r.status, 0) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_EQ(r.out.rfind("voltex: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
}

}  // namespace

TEST(Cli, BadFilesGiveOneLineErrors) {
    std::string truncated = temp_file("truncated.nrrd",
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\nshort");
    expect_one_line_error(run_cli("info " + truncated), "truncated.nrrd");
    std::string bad_type = temp_file("badtype.nrrd",
        "NRRD0004\ntype: double\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n");
    expect_one_line_error(run_cli("info " + bad_type), "type");
    std::string huge = temp_file("huge.nrrd",
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1048576 1048576 1048576\nencoding: raw\n\n");
    expect_one_line_error(run_cli("info " + huge), "huge.nrrd");
    expect_one_line_error(run_cli("info " + output_dir() + "/does-not-exist.nii"), "does-not-exist.nii");
    expect_one_line_error(run_cli("render --volume " + output_dir() + "/x.vol"), "x.vol");
    std::string bad_scene = temp_file("bad_scene.json", R"({"volumes": [{"path": "a.nii", "encoding": "bc7"}]})");
    expect_one_line_error(run_cli("render " + bad_scene), "bad_scene.json");
    std::string bad_tf = temp_file("bad_tf.json", R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 7]]})");
    expect_one_line_error(run_cli("render --tf " + bad_tf + " -o " + output_dir() + "/never.png"), "bad_tf.json");
}

TEST(Cli, BadOptionsGiveOneLineErrors) {
    expect_one_line_error(run_cli("render --width 0"), "--width");
    expect_one_line_error(run_cli("render --spacing -1"), "--spacing");
    expect_one_line_error(run_cli("render --encoding dxt9"), "--encoding");
    expect_one_line_error(run_cli("render --frobnicate 3"), "--frobnicate");
    expect_one_line_error(run_cli("render --budget lots"), "--budget");
    expect_one_line_error(run_cli("render --device no-such-gpu"), "no-such-gpu");
    // --only picks among the default volumes; with --volume it would be ignored unsaid.
    expect_one_line_error(run_cli("bench compress --only mri --volume " + source_dir() + "/assets/volumes/cthead_128x128x113.nrrd"),
                          "--only");
}

TEST(Cli, SceneOverBudgetIsRefusedWithTheBytes) {
    std::string out = output_dir() + "/over_budget.png";
    fs::remove(out);
    CommandRun r = run_cli("render --encoding rgba8 --budget 4MiB -o " + out);
    expect_one_line_error(r, "budget");
    EXPECT_NE(r.out.find("bytes"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
}

// The large-volume case at test size: the CT head resampled to 512x512x448 16-bit (224 MiB of
// samples) under a 256 MiB device budget. As rgba8 (448 MiB of textures) it is refused before
// any work; as bc4 (56 MiB) and bc3 (112 MiB) it renders, and the process's peak host memory
// stays within the samples + the textures + 300 MiB (issue 13's bound for 1024^3).
// Under AddressSanitizer (the sanitizer build) the volume is an eighth of the size and the
// memory bound is not checked: the sanitizer's shadow memory and slowness (188 s for the full
// size) would measure the sanitizer, not voltex.
#ifdef VOLTEX_ASAN
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

TEST(Cli, LargeVolumeRendersAsScalarsAndBlocksWhereRgba8IsRefused) {
    const std::string ct = shared_data("CThead_256x256x113_int16be.raw.gz");
    VOLTEX_REQUIRE_FILE(ct);
    const uint32_t n = kSanitized ? 256 : 512, nz = kSanitized ? 224 : 448;
    nlohmann::json scene = {
        {"volumes",
         {{{"path", ct},
           {"tf", "ct-bone"},
           {"raw", {{"dims", {256, 256, 113}}, {"type", "i16"}, {"endian", "big"}, {"spacing", {1, 1, 2}}}},
           {"resample", {n, n, nz}},
           {"rescale", {1, -1024}}}}},
        {"image", {{"width", 128}, {"height", 128}}},
        {"render", {{"budget", kSanitized ? "32MiB" : "256MiB"}}}};
    const std::string path = temp_file("large_volume.json", scene.dump());
    const std::string png = output_dir() + "/large_volume.png";
    fs::remove(png);
    CommandRun refused = run_cli("render " + path + " --encoding rgba8 -o " + png);
    expect_one_line_error(refused, "budget");
    EXPECT_FALSE(fs::exists(png));
    const uint64_t samples = uint64_t(n) * n * nz * 2;
    for (const char* e : {"bc4", "bc3"}) {
        SCOPED_TRACE(e);
        const std::string stats = output_dir() + "/large_volume_" + e + ".json";
        CommandRun r = run_cli("render " + path + " --encoding " + e + " -o " + png + " --stats " + stats);
        ASSERT_EQ(r.status, 0) << r.out;
        std::ifstream in(stats);
        const nlohmann::json j = nlohmann::json::parse(in);
        const uint64_t textures = j["memory"]["texture_bytes"].get<uint64_t>();
        const uint64_t peak = j["host_memory"]["peak"].get<uint64_t>();
        EXPECT_EQ(j["settings"]["volumes"][0]["dims"], nlohmann::json({n, n, nz}));
        EXPECT_LE(textures, samples / (std::string(e) == "bc4" ? 4 : 2));  // 1/2 and 1 byte a voxel, empty bricks skipped
        std::cout << e << ": textures " << (textures >> 20) << " MiB, peak host " << (peak >> 20) << " MiB\n";
        if (!kSanitized) {
            EXPECT_LE(peak, samples + textures + (uint64_t(300) << 20));
        }
    }
}

TEST(Cli, FailedRunLeavesThePreviousOutputIntact) {
    std::string out = output_dir() + "/keep.png";
    std::string previous = "previous content";
    temp_file("keep.png", previous);
    CommandRun r = run_cli("render --volume " + output_dir() + "/missing.nrrd -o " + out);
    EXPECT_NE(r.status, 0);
    std::ifstream in(out, std::ios::binary);
    std::string now((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(now, previous);
}

TEST(Cli, RenderWritesPngAndStats) {
    std::string out = output_dir() + "/cli_render.png", stats = output_dir() + "/cli_stats.json";
    fs::remove(out);
    CommandRun r = run_cli("render --width 64 --height 48 --validation --quiet -o " + out + " --stats " + stats);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet, and validation found nothing
    ASSERT_TRUE(fs::exists(out));
    std::ifstream s(stats);
    std::string text((std::istreambuf_iterator<char>(s)), {});
    EXPECT_NE(text.find("\"spacing_voxels\": 0.5"), std::string::npos);
    // The default scene asks for no target precision: the probe picks RGBA32F on lavapipe,
    // which rounds half-float blends toward zero (render/blend_probe.h).
    EXPECT_NE(text.find("\"framebuffer_asked\": \"auto\""), std::string::npos) << text;
    EXPECT_NE(text.find("\"framebuffer\": \"rgba"), std::string::npos) << text;
    EXPECT_NE(text.find("\"framebuffer_choice\": \"auto: "), std::string::npos) << text;
    EXPECT_NE(text.find("\"validation_messages\": 0"), std::string::npos);
    // A render with no budget and no cache streams every brick to the device as it is encoded.
    {
        const nlohmann::json c = nlohmann::json::parse(text).at("counts");
        EXPECT_GE(c.at("bricks").get<int>(), 1);
        EXPECT_EQ(c.at("streamed_bricks"), c.at("bricks"));
        const std::string budgeted = output_dir() + "/cli_stats_budget.json";
        ASSERT_EQ(run_cli("render --width 64 --height 48 --quiet --budget 1G -o " + out + " --stats " + budgeted).status, 0);
        std::ifstream b(budgeted);
        EXPECT_EQ(nlohmann::json::parse(b).at("counts").at("streamed_bricks"), 0) << "a budget is checked before any texture";
    }
    // Host memory measured at the end of each stage: peaks never fall from stage to stage (but
    // for the kernel's per-thread counter slack, 64 pages a thread), and the read's peak holds
    // at least the samples it read.
    const nlohmann::json j = nlohmann::json::parse(text);
    const nlohmann::json& m = j.at("host_memory");
    const nlohmann::json& v = m.at("volumes").at(0);
    const uint64_t voxels = m.at("voxel_bytes");
    EXPECT_EQ(voxels, 128u * 128 * 113 * 2);  // the default scene's CT head, i16: two bytes a voxel
    std::vector<uint64_t> peaks = {v.at("peak_after_read"), v.at("peak_after_classify"), v.at("peak_after_encode"),
                                   v.at("peak_after_prepare"), m.at("peak_after_upload"), m.at("peak_after_frame"),
                                   m.at("peak")};
    EXPECT_GT(peaks[0], voxels);
    for (std::size_t i = 1; i < peaks.size(); ++i) EXPECT_GE(peaks[i] + (4u << 20), peaks[i - 1]) << "stage " << i;
}

TEST(Cli, MemoryReportsBc3AsAQuarter) {
    CommandRun r = run_cli("memory --json --encoding rgba8,bc3");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("\"ratio_to_rgba8\": 0.25"), std::string::npos) << r.out;
}

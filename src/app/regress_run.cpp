#include "app/regress_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "app/cli_args.h"
#include "app/scene_options.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

// The scene file with the case's options applied exactly as `voltex render` applies them.
Scene case_scene(const SuiteCase& c, const RegressSettings& settings) {
    std::vector<std::string> argv{c.scene};
    argv.insert(argv.end(), c.options.begin(), c.options.end());
    Args args(argv, {"--orthographic"});
    Scene scene = scene_from_args(args);
    args.finish();
    scene.render.cache_dir = settings.cache_dir;
    return scene;
}

// Case names are free text; file names made from them keep to characters every file
// system and CI artefact store accepts.
std::string file_stem(const std::string& name) {
    std::string s;
    for (char ch : name) {
        const bool plain = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                           ch == '-' || ch == '_' || ch == '.';
        s += plain ? ch : '_';
    }
    return s.empty() || s[0] == '.' ? "_" + s : s;
}

void run(CaseResult& r, const SuiteCase& c, VulkanContext& ctx, WorkerPool& pool, const RegressSettings& settings) {
    // Read the golden image first: a missing one is an error in milliseconds, not after a render.
    Rgba8Image expected;
    if (!settings.update) {
        std::error_code ec;
        if (!fs::exists(c.golden, ec) && !ec)  // other errors: read_png_rgba8 names them
            throw file_error(c.golden, "golden image not found (voltex regress --update writes it)");
        expected = read_png_rgba8(c.golden);
    }
    const std::size_t messages_before = ctx.validation_message_count();
    const Scene scene = case_scene(c, settings);
    PrepareOptions po;
    po.max_image_dim = ctx.max_image_dim_3d();
    po.cache_dir = settings.cache_dir;
    const PreparedScene prepared = prepare_scene(scene, pool, po);
    for (const auto& v : prepared.volumes) {
        r.bricks += v.textures.bricks.size();
        r.cache_hits += v.textures.cache_hits;
    }
    const HeadlessResult result = render_headless(ctx, prepared, pool);
    if (const std::size_t n = ctx.validation_message_count() - messages_before; n > 0) {
        const auto messages = ctx.validation_messages();
        std::string last = messages.empty() ? "" : messages.back();
        std::replace(last.begin(), last.end(), '\n', ' ');  // the report's message is one line
        throw Error(std::to_string(n) + " Vulkan validation message(s), last: " + last);
    }

    if (settings.update) {
        create_parent_folders(c.golden);  // a new case's golden image may be the first in its folder
        write_png_rgba8(c.golden, result.picture);  // atomic: temp file, then rename
        r.outcome = CaseResult::Outcome::Updated;
        r.message = "golden image rewritten (" + std::to_string(result.picture.width) + "x" +
                    std::to_string(result.picture.height) + ")";
        r.written.push_back(c.golden);
        return;
    }
    r.verdict = judge_images(expected, result.picture, c.tolerance);
    r.outcome = r.verdict->pass ? CaseResult::Outcome::Pass : CaseResult::Outcome::Fail;
    r.message = r.verdict->summary;
    if (r.verdict->pass || settings.diff_dir.empty()) return;
    const std::string stem = (fs::path(settings.diff_dir) / file_stem(c.name)).string();
    create_parent_folders(stem);
    if (r.verdict->same_size) {
        write_png_rgba8(stem + ".diff.png",
                        marked_diff_image(expected, result.picture, c.tolerance.max_diff, settings.amplify));
        r.written.push_back(stem + ".diff.png");
    }
    // The actual image is what to commit as the new golden if the change was meant.
    write_png_rgba8(stem + ".actual.png", result.picture);
    r.written.push_back(stem + ".actual.png");
}

}  // namespace

const char* outcome_word(CaseResult::Outcome o) {
    switch (o) {
    case CaseResult::Outcome::Pass: return "PASS";
    case CaseResult::Outcome::Fail: return "FAIL";
    case CaseResult::Outcome::Updated: return "UPDATED";
    case CaseResult::Outcome::Error: break;
    }
    return "ERROR";
}

CaseResult run_case(const SuiteCase& c, VulkanContext& ctx, WorkerPool& pool, const RegressSettings& settings) {
    CaseResult r;
    r.c = &c;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        run(r, c, ctx, pool, settings);
    } catch (const Error& e) {
        r.outcome = CaseResult::Outcome::Error;
        r.message = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

}  // namespace voltex

// voltex render [SCENE.json] [-o out.png] [options]: headless render to PNG, and with
// --golden G.png the render-and-compare step of a regression test.
#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/image_check.h"
#include "app/run_stats.h"
#include "app/scene_options.h"
#include "gpu/streamed_upload.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "util/atomic_file.h"
#include "util/colour_error.h"
#include "util/image_compare.h"
#include "util/png_io.h"
#include "util/process_memory.h"

namespace voltex {

namespace {

bool has_golden_option(const CommandArgs& argv) {
    return std::any_of(argv.begin(), argv.end(),
                       [](const std::string& a) { return a == "--golden" || a.rfind("--golden=", 0) == 0; });
}

int render(const CommandArgs& argv) {
    Args args(argv, {"--orthographic", "--validation", "--quiet", "--update-golden"});
    Scene scene = scene_from_args(args);
    auto golden = args.value("--golden");
    const bool update_golden = args.flag("--update-golden");
    if (update_golden && !golden) throw Error("--update-golden: needs --golden FILE.png, the image to rewrite");
    if (!golden)
        for (const char* check : {"--max-diff", "--max-fraction", "--psnr", "--diff", "--amplify"})
            if (args.value(check)) throw Error(std::string(check) + ": only with --golden (or see voltex compare)");
    const ImageTolerance tolerance = tolerance_from_args(args);
    const DiffImageOptions diff = diff_options_from_args(args);
    // Checking against a golden image is a test step; a stray voltex.png in the working
    // directory would be litter, so then only an explicit -o writes the render.
    std::optional<std::string> out = args.value("-o");
    if (!out && !golden) out = "voltex.png";
    auto stats_path = args.value("--stats");
    bool validation = args.flag("--validation");
    bool quiet = args.flag("--quiet");
    auto reference_step = args.number("--reference");
    if (reference_step && *reference_step <= 0) throw Error("--reference: the step must be positive");
    args.finish();

    // The golden image is read before rendering: a missing or corrupt one fails in
    // milliseconds instead of after the render.
    Rgba8Image expected;
    if (golden && !update_golden) {
        std::error_code ec;
        if (!std::filesystem::exists(*golden, ec) && !ec)  // other errors: read_png_rgba8 names them
            throw file_error(*golden, "golden image not found (--update-golden writes it)");
        expected = read_png_rgba8(*golden);
    }

    auto t0 = std::chrono::steady_clock::now();
    WorkerPool pool(scene.render.threads);
    ContextOptions co;
    co.validation = validation;
    co.device = scene.render.device;
    // The device starts (about 0.1 s on lavapipe, loading the driver) while the files are read.
    std::optional<VulkanContext> device;
    std::exception_ptr device_failed;
    std::thread starter([&] {
        try {
            device.emplace(co);
        } catch (...) {
            device_failed = std::current_exception();
        }
    });
    std::vector<ReadVolume> reads;
    try {
        reads = read_scene_volumes(scene, pool);
    } catch (...) {
        starter.join();  // a file's error first: it is what the user can fix
        throw;
    }
    starter.join();
    if (device_failed) std::rethrow_exception(device_failed);
    VulkanContext& ctx = *device;
    PrepareOptions po;
    po.max_image_dim = ctx.max_image_dim_3d();
    po.cache_dir = scene.render.cache_dir;
    po.keep_scalars = reference_step.has_value();  // only the CPU reference reads them after prepare
    po.texture_budget = ctx.device_heap_bytes();     // an oversized scene is refused before its work
    // Textures made slab by slab go to the device as they are encoded, so no encoded texture
    // is held on the host. Not under a scene budget, which is checked (with the target)
    // before any texture is allocated, nor with a cache, which keeps the bytes.
    std::optional<StreamedUpload> streamed;
    if (!scene.render.budget && po.cache_dir.empty()) po.sink = &streamed.emplace(ctx);
    PreparedScene prepared = prepare_scene(scene, std::move(reads), pool, po);
    // The bytes of the samples as read, for --stats (prepare may have released the samples).
    uint64_t voxel_bytes = 0;
    for (const PreparedVolume& v : prepared.volumes)
        voxel_bytes += uint64_t(v.dims[0]) * v.dims[1] * v.dims[2] * voxel_type_size(v.type);
    HeadlessResult result = render_headless(ctx, prepared, pool, streamed ? &*streamed : nullptr);
    if (out) write_png_rgba8(*out, result.picture);
    // --reference STEP: how far this image is from the CPU reference at that step (voxels).
    std::optional<ImageDiff> error;
    ColourError colour;
    if (reference_step) {
        ReferenceImage ref = render_scene_reference(prepared, result.camera, *reference_step, pool);
        error = compare_with_reference(result.picture, ref);
        colour = colour_error(rgb_from_rgba8(result.picture), std::vector<float>(ref.rgb.begin(), ref.rgb.end()),
                              scene.render.background);
        if (!quiet)
            std::cout << "against the CPU reference (step " << *reference_step << " voxel): PSNR " << error->psnr
                      << " dB, RMSE " << error->rmse << ", max " << error->max_abs << ", SSIM " << error->ssim
                      << ", bias r/g/b " << colour.bias[0] << "/" << colour.bias[1] << "/" << colour.bias[2]
                      << " over " << colour.foreground_pixels << " foreground pixels\n";
    }
    double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    const std::string shown = out ? *out : "rendered image";
    if (!quiet)
        std::cout << shown << ": " << result.picture.width << "x" << result.picture.height << ", "
                  << result.frame.planes << " slices, " << format_bytes(result.texture_bytes)
                  << " of volume textures on " << ctx.device_name() << ", frame "
                  << result.frame.geometry_ms + result.frame.gpu_ms << " ms\n";
    int status = 0;
    std::optional<ImageVerdict> verdict;
    if (golden && update_golden) {
        create_parent_folders(*golden);  // a new golden image may be the first in its folder
        write_png_rgba8(*golden, result.picture);  // atomic: temp file, then rename
        std::cout << "voltex render: golden image " << *golden << " written (" << result.picture.width << "x"
                  << result.picture.height << ")\n";
    } else if (golden) {
        verdict = judge_images(expected, result.picture, tolerance);
        if (diff.path && verdict->same_size)
            write_png_rgba8(*diff.path, marked_diff_image(expected, result.picture, tolerance.max_diff, diff.amplify));
        if (!quiet || !verdict->pass) std::cout << verdict_line("render", *golden, shown, *verdict) << "\n";
        status = verdict_status(*verdict);
    }
    if (stats_path) {
        nlohmann::json j;
        j["command"] = "render";
        j["output"] = out ? nlohmann::json(*out) : nlohmann::json(nullptr);
        if (verdict) j["golden"] = verdict_json(*golden, shown, *verdict);
        j["device"] = ctx.device_name();
        j["threads"] = pool.thread_count();
        j["settings"] = scene_settings_json(prepared);
        j["settings"]["framebuffer"] = framebuffer_name(result.framebuffer.format);
        j["settings"]["framebuffer_choice"] = result.framebuffer.reason;
        j["times_ms"] = {{"read", prepared.times.read_ms},
                         {"classify", prepared.times.classify_ms},
                         {"encode", prepared.times.encode_ms},
                         {"upload", result.upload_ms},
                         {"preintegration_tables", result.preintegration_ms},
                         {"slice_geometry", result.frame.geometry_ms},
                         {"draw", result.frame.gpu_ms},
                         {"frame", result.frame.geometry_ms + result.frame.gpu_ms},
                         {"total", total_ms}};
        // Streamed bricks went to the device while they were encoded: their copies are in
        // "encode", and "upload" holds only the bricks uploaded from host textures.
        std::size_t bricks = 0, streamed_bricks = 0;
        for (const PreparedVolume& v : prepared.volumes)
            for (const PreparedBrick& b : v.textures.bricks) {
                ++bricks;
                streamed_bricks += on_device_only(b) ? 1 : 0;
            }
        j["counts"] = {{"planes", result.frame.planes}, {"steps_per_slice", result.frame.steps_per_slice},
                       {"polygons", result.frame.polygons},
                       {"draw_calls", result.frame.draw_calls},
                       {"bricks", bricks},
                       {"streamed_bricks", streamed_bricks}};
        j["memory"] = {{"device_bytes_while_rendering", result.device_bytes},
                       {"texture_bytes", result.texture_bytes},
                       {"peak_bytes", ctx.ledger().peak()}};
        // Measured, not estimated: the process's peak resident bytes at the end of each stage
        // (each includes the stages before it), per volume for the preparation.
        nlohmann::json stages = nlohmann::json::array();
        for (const PreparedVolume& v : prepared.volumes)
            stages.push_back({{"path", v.spec.path},
                              {"peak_after_read", v.peaks.read},
                              {"peak_after_classify", v.peaks.classify},
                              {"peak_after_encode", v.peaks.encode},
                              {"peak_after_prepare", v.peaks.prepared}});
        const ResidentMemory end = resident_memory();
        j["host_memory"] = {{"voxel_bytes", voxel_bytes},
                            {"volumes", stages},
                            {"peak_after_upload", result.peak_after_upload},
                            {"peak_after_frame", result.peak_after_frame},
                            {"peak", std::max(end.peak, result.peak_after_frame)},  // the kernel sums its counters lazily
                            {"resident_at_end", end.current}};
        j["validation_messages"] = ctx.validation_message_count();
        if (error)
            j["error_vs_reference"] = {{"reference_step_voxels", *reference_step},
                                       {"rmse", error->rmse},
                                       {"psnr_db", error->psnr},
                                       {"max_abs", error->max_abs},
                                       {"ssim", error->ssim},
                                       {"bias_rgb", {colour.bias[0], colour.bias[1], colour.bias[2]}},
                                       {"chroma_gr", colour.chroma_gr},
                                       {"chroma_gb", colour.chroma_gb},
                                       {"foreground_pixels", colour.foreground_pixels}};
        write_json_file(*stats_path, j);
    }
    if (ctx.validation_enabled() && ctx.validation_message_count() > 0) {
        std::cerr << "voltex: " << ctx.validation_message_count() << " Vulkan validation message(s)\n";
        return 3;
    }
    return status;
}

}  // namespace

// With --golden, a render is a test step and follows compare's exit status: any error is 2,
// so that 1 always means "the picture changed".
int cmd_render(const CommandArgs& argv) {
    if (!has_golden_option(argv)) return render(argv);
    try {
        return render(argv);
    } catch (const Error& e) {
        std::cerr << "voltex: " << e.what() << "\n";
        return 2;
    }
}

}  // namespace voltex

// voltex render [SCENE.json] [-o out.png] [options]: headless render to PNG.
#include <chrono>
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/run_stats.h"
#include "app/scene_options.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "util/colour_error.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {

int cmd_render(const CommandArgs& argv) {
    Args args(argv, {"--orthographic", "--validation", "--quiet"});
    Scene scene = scene_from_args(args);
    std::string out = args.value("-o").value_or("voltex.png");
    auto stats_path = args.value("--stats");
    bool validation = args.flag("--validation");
    bool quiet = args.flag("--quiet");
    auto reference_step = args.number("--reference");
    if (reference_step && *reference_step <= 0) throw Error("--reference: the step must be positive");
    args.finish();

    auto t0 = std::chrono::steady_clock::now();
    WorkerPool pool(scene.render.threads);
    ContextOptions co;
    co.validation = validation;
    co.device = scene.render.device;
    VulkanContext ctx(co);
    PrepareOptions po;
    po.max_image_dim = ctx.max_image_dim_3d();
    po.cache_dir = scene.render.cache_dir;
    PreparedScene prepared = prepare_scene(scene, pool, po);
    HeadlessResult result = render_headless(ctx, prepared, pool);
    write_png_rgba8(out, result.picture.width, result.picture.height, result.picture.rgba.data());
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

    if (!quiet)
        std::cout << out << ": " << result.picture.width << "x" << result.picture.height << ", "
                  << result.frame.planes << " slices, " << format_bytes(result.texture_bytes)
                  << " of volume textures on " << ctx.device_name() << ", frame "
                  << result.frame.geometry_ms + result.frame.gpu_ms << " ms\n";
    if (stats_path) {
        nlohmann::json j;
        j["command"] = "render";
        j["output"] = out;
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
        j["counts"] = {{"planes", result.frame.planes},
                       {"polygons", result.frame.polygons},
                       {"draw_calls", result.frame.draw_calls}};
        j["memory"] = {{"device_bytes_while_rendering", result.device_bytes},
                       {"texture_bytes", result.texture_bytes},
                       {"peak_bytes", ctx.ledger().peak()}};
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
    return 0;
}

}  // namespace voltex

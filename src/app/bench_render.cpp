// voltex bench render: the comparison run of issue 4. For a scene (by default the four-volume
// scene in assets/scenes/four_volumes.json):
//  1. device memory as RGBA8 and BC3 against the budget (768 MiB in that scene), and which fits;
//  2. a render of the scene with the first encoding that fits, to PNG;
//  3. with no budget (the device heap), the frame time of a --frames orbit for RGBA8 and for
//     BC3, measured in one run, median and ratio: does compression cost display speed?
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/bench_peers.h"
#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "scene/gpu_scene.h"
#include "scene/memory_report.h"
#include "util/assets.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"
#include "util/png_io.h"

namespace voltex {

namespace {

// What each encoding's frame costs with and without what the renderer leaves out: early ray
// termination (front to back) and empty-space skipping by occupancy cells, every variant's
// frames interleaved with the others' in one orbit.
template <class Side>
void bench_skipping(VulkanContext& ctx, std::vector<Side>& sides, uint32_t frames) {
    struct Variant {
        const char* name;
        bool front_to_back;
        uint32_t cell;
    };
    const Variant variants[] = {{"back to front, whole bricks", false, 0},
                                {"back to front, 16^3 cells", false, 16},
                                {"front to back, whole bricks", true, 0},
                                {"front to back, 16^3 cells", true, 16},
                                {"front to back, 8^3 cells", true, 8}};
    struct Run {
        std::unique_ptr<Renderer> renderer;
        std::vector<double> ms;
        FrameInfo last;
    };
    std::vector<std::vector<Run>> runs(sides.size());
    for (std::size_t i = 0; i < sides.size(); ++i) {
        PreparedScene& s = *sides[i].scene;
        RenderSpec& r = s.scene.render;
        const uint32_t cell = r.occupancy_cell;
        for (const Variant& v : variants) {
            Run run;
            run.renderer = std::make_unique<Renderer>(ctx, TargetDesc{r.width, r.height, target_format(ctx, s).format,
                                                                      r.background});
            RenderModes m = render_modes(r);
            m.compositing.front_to_back = v.front_to_back;
            run.renderer->set_modes(m);
            r.occupancy_cell = v.cell;
            run.renderer->set_scene(draw_volumes(s, sides[i].gpu), draw_boxes(s, sides[i].gpu));
            r.occupancy_cell = cell;
            runs[i].push_back(std::move(run));
        }
    }
    for (uint32_t f = 0; f <= frames; ++f)
        for (std::size_t i = 0; i < sides.size(); ++i)
            for (Run& run : runs[i]) {
                PreparedScene& s = *sides[i].scene;
                const CameraParams cam = orbit_frame(s.scene.camera, f, frames);
                Camera c = make_orbit_camera(cam, s.centre, s.radius, s.scene.render.width, s.scene.render.height);
                FrameInfo info = run.renderer->render(c, s.centre, s.scene.render.spacing * s.delta0, s.delta0);
                if (f == 0) continue;
                run.ms.push_back(info.geometry_ms + info.gpu_ms);
                run.last = info;
            }
    std::cout << "\nwhat the frame leaves out, median of " << frames << " frames, variants interleaved:\n";
    for (std::size_t i = 0; i < sides.size(); ++i) {
        const double base = median(runs[i][0].ms);
        for (std::size_t k = 0; k < runs[i].size(); ++k) {
            const Run& run = runs[i][k];
            char line[256];
            std::snprintf(line, sizeof line, "  %-6s %-28s %8.1f ms  x%.2f  (%u polygons, %u draws, geometry %.1f ms)\n",
                          encoding_name(sides[i].e), variants[k].name, median(run.ms), base / median(run.ms),
                          run.last.polygons, run.last.draw_calls, run.last.geometry_ms);
            std::cout << line;
        }
    }
}

}  // namespace

int bench_render(const CommandArgs& argv) {
    Args args(argv, {"--orthographic", "--validation", "--skipping", "--peers"});
    auto positional = args.positionals();
    if (positional.empty() && args.values("--volume").empty()) {
        // The comparison scene is the default here, not the built-in render scene.
        CommandArgs with_scene = argv;
        with_scene.insert(with_scene.begin(), asset_path("scenes/four_volumes.json"));
        return bench_render(with_scene);
    }
    Scene scene = scene_from_args(args);
    auto frames = args.count("--frames", 1, 1000).value_or(10);
    std::string out = args.value("-o").value_or("bench_render.png");
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    const bool skipping = args.flag("--skipping");
    const bool peers = args.flag("--peers");
    const ContextOptions co = context_options(args, scene);
    args.finish();

    VulkanContext ctx(co);
    WorkerPool pool(scene.render.threads);
    std::cout << "voltex bench render: " << scene.source << "\n" << machine_description() << "\ndevice: "
              << ctx.device_name() << ", " << pool.thread_count() << " encoder threads\n\n";

    // 1. Memory, from the planned bricks: nothing encoded yet.
    auto t0 = std::chrono::steady_clock::now();
    PreparedScene planned = prepare_scene(scene, pool, {ctx.max_image_dim_3d(), false});
    std::cout << "read + classify: "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    MemoryReport mem = memory_report(ctx, planned, {"rgba8", "bc3", "r8", "r16"});
    std::cout << memory_report_text(mem, false) << "\n";

    // 2. Render with each encoding under the scene's budget; the one that does not fit is
    //    refused before allocating, with the bytes named.
    std::vector<std::pair<Encoding, PreparedScene>> encoded;
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3}) {
        PreparedScene s = planned;
        auto te = std::chrono::steady_clock::now();
        for (auto& v : s.volumes) reencode(v, e, v.spec.quality, pool);
        update_bounds(s);
        double encode_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count();
        std::cout << encoding_name(e) << ": encoded in " << encode_s << " s; ";
        try {
            HeadlessResult r = render_headless(ctx, s, pool);
            std::string path = with_suffix(out, encoding_name(e));
            write_png_rgba8(path, r.picture);
            std::cout << "fits the budget, rendered to " << path << " (" << r.frame.planes << " slices, "
                      << r.frame.draw_calls << " draws)\n";
        } catch (const Error& err) {
            std::cout << "refused: " << err.what() << "\n";
        }
        encoded.emplace_back(e, std::move(s));
    }

    // 3. Frame times with no budget, both encodings in this run, frames interleaved so that
    //    machine noise hits both alike.
    struct Side {
        Encoding e;
        PreparedScene* scene;
        GpuScene gpu;
        std::unique_ptr<Renderer> renderer;
        std::vector<double> ms;
    };
    std::vector<Side> sides;
    for (auto& [e, s] : encoded) {
        s.scene.render.budget.reset();
        sides.push_back({e, &s, upload_scene(ctx, s), nullptr, {}});
    }
    for (auto& side : sides) {
        const RenderSpec& r = side.scene->scene.render;
        side.renderer = std::make_unique<Renderer>(
            ctx, TargetDesc{r.width, r.height, target_format(ctx, *side.scene).format, r.background});
        side.renderer->set_modes(render_modes(r));
        write_preintegration(ctx, side.gpu, *side.scene, r.spacing * side.scene->delta0, pool);
        side.renderer->set_scene(draw_volumes(*side.scene, side.gpu), draw_boxes(*side.scene, side.gpu));
    }
    std::cout << "\nframe times, " << frames << "-frame orbit (+" << 360.0 / frames
              << " deg azimuth a frame), one warm-up frame each, frames interleaved:\n";
    std::ostringstream csv_text;
    csv_text << "encoding,frame,azimuth,frame_ms,geometry_ms,draw_ms,slices\n";
    for (uint32_t f = 0; f <= frames; ++f)
        for (auto& side : sides) {
            PreparedScene& s = *side.scene;
            const CameraParams cam = orbit_frame(s.scene.camera, f, frames);
            Camera c = make_orbit_camera(cam, s.centre, s.radius, s.scene.render.width, s.scene.render.height);
            FrameInfo info = side.renderer->render(c, s.centre, s.scene.render.spacing * s.delta0, s.delta0);
            if (f == 0) continue;  // warm-up
            double ms = info.geometry_ms + info.gpu_ms;
            side.ms.push_back(ms);
            csv_text << encoding_name(side.e) << "," << f << "," << cam.azimuth_deg << "," << ms << ","
                     << info.geometry_ms << "," << info.gpu_ms << "," << info.planes << "\n";
        }
    double rgba = median(sides[0].ms), bc3 = median(sides[1].ms);
    char line[256];
    std::snprintf(line, sizeof line, "  rgba8: median %.1f ms\n  bc3:   median %.1f ms\n  bc3 / rgba8 = %.3f\n", rgba,
                  bc3, bc3 / rgba);
    std::cout << line;
    if (skipping) bench_skipping(ctx, sides, frames);
    if (peers) {
        const std::filesystem::path work = std::filesystem::temp_directory_path() /
                                           ("voltex-peers-" + std::to_string(::getpid()));
        std::filesystem::create_directories(work);
        struct Cleanup {
            std::filesystem::path p;
            ~Cleanup() {
                std::error_code ec;
                std::filesystem::remove_all(p, ec);
            }
        } cleanup{work};
        csv_text << bench_peers(ctx, *sides[0].scene, pool, frames, out, work.string());
    }
    const std::string machine = machine_description() + "; device " + ctx.device_name();
    const std::string text = "# " + machine + "\n" + csv_text.str();
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        PlotCsv data(csv, *plot, text);
        run_plot_script("render", data.path(), *plot, {"--machine", machine});
    }
    return 0;
}

}  // namespace voltex

// voltex tradeoff [SCENE.json] [options] [--csv F] [--plot F.png] [--images DIR]
// Sweeps encoder quality, encoding, slice spacing and target precision and measures time,
// memory and image error against the CPU reference. Without a scene or --volume: the MRI
// brain and the CT head of ../shared/data, each as its own dataset.
#include <filesystem>
#include <iostream>

#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "app/tradeoff_sweep.h"
#include "scene/gpu_scene.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"

namespace voltex {
namespace {

Scene dataset_scene(const std::string& path, const std::string& tf, std::optional<RawOptions> raw,
                    double intercept, double rotate_x) {
    Scene s;
    s.source = path;
    VolumeSpec v;
    v.path = path;
    v.tf = tf;
    v.raw = raw;
    v.rescale_intercept = intercept;
    v.rotate_axis = {1, 0, 0};
    v.rotate_deg = rotate_x;
    s.volumes = {v};
    return s;
}

}  // namespace

int cmd_tradeoff(const CommandArgs& argv) {
    Args args(argv, {"--orthographic", "--validation"});
    bool given = !args.positionals().empty() || !args.values("--volume").empty();
    std::vector<std::pair<std::string, Scene>> datasets;
    // Shared options apply to every dataset: parse them once onto a template scene.
    Scene options_scene = scene_from_args(args);
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    auto images = args.value("--images");
    SweepOptions so;
    if (auto f = args.count("--frames", 1, 100)) so.frames = int(*f);
    if (auto r = args.number("--reference-step")) {
        if (*r <= 0) throw Error("--reference-step: must be positive");
        so.reference_step = *r;
    }
    const ContextOptions co = context_options(args, options_scene);
    bool size_given = false;
    for (auto& a : argv) size_given = size_given || a == "--width" || a == "--height";
    args.finish();

    if (given) {
        datasets.push_back({std::filesystem::path(options_scene.volumes[0].path).stem().string(), options_scene});
    } else {
        const std::string data = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/";
        datasets.push_back({"mri-brain", dataset_scene("/usr/share/mricron/templates/ch2better.nii.gz", "mri-brain",
                                                      std::nullopt, 0, 0)});
        datasets.push_back({"ct-head", dataset_scene(data + "CThead_256x256x113_int16be.raw.gz", "ct-bone",
                                                    RawOptions{{256, 256, 113}, VoxelType::I16, true, {1, 1, 2}, 0},
                                                    -1024, 180)});
        for (auto& [name, s] : datasets) {
            s.camera = options_scene.camera;
            s.render = options_scene.render;
        }
    }
    if (images) std::filesystem::create_directories(*images);
    so.image_dir = images.value_or("");

    VulkanContext ctx(co);
    WorkerPool pool(options_scene.render.threads);
    std::vector<TradeoffPoint> points;
    for (auto& [name, scene] : datasets) {
        if (!size_given) scene.render.width = scene.render.height = 256;  // the reference is costly
        PreparedScene prepared = prepare_scene(scene, pool, {ctx.max_image_dim_3d(), false});
        const FramebufferFormat target = target_format(ctx, prepared).format;
        auto p = run_sweep(ctx, std::move(prepared), name, default_sweep(target), so, pool);
        points.insert(points.end(), p.begin(), p.end());
    }
    mark_pareto(points);
    std::cout << "voltex tradeoff\n" << machine_description() << "\ndevice: " << ctx.device_name() << "; "
              << so.frames << " timed frames per point (median); reference step " << so.reference_step
              << " voxel; error over RGB of the 8-bit image against the reference\n\n"
              << tradeoff_table(points);
    const std::string machine = machine_description() + "; device " + ctx.device_name();
    const std::string text = "# " + machine + "\n" + tradeoff_csv(points);
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        PlotCsv data(csv, *plot, text);
        run_plot_script("tradeoff-time", data.path(), *plot, {"--machine", machine});
        run_plot_script("tradeoff-memory", data.path(), with_suffix(*plot, "memory"), {"--machine", machine});
        std::cout << "plots: " << *plot << ", " << with_suffix(*plot, "memory") << "\n";
    }
    return 0;
}

}  // namespace voltex

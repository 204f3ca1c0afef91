// voltex memory [SCENE.json] [--volume ...] [--encoding rgba8,bc3,...] [--budget SIZE]
//               [--json] [--csv F] [--plot F.png] [--images]
// Device memory of the scene per image, per volume and in total for each encoding, from
// VkMemoryRequirements, without encoding or rendering anything.
#include <filesystem>
#include <iostream>

#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "scene/memory_report.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"

namespace voltex {

int cmd_memory(const CommandArgs& all_args) {
    // --encoding takes a list here; keep it away from the shared option, which takes one.
    std::vector<std::string> encodings = {"rgba8", "bc3", "r8", "r16"};
    CommandArgs argv;
    for (std::size_t i = 0; i < all_args.size(); ++i) {
        if (all_args[i] == "--encoding" && i + 1 < all_args.size())
            encodings = split_list(all_args[++i]);
        else if (all_args[i].rfind("--encoding=", 0) == 0)
            encodings = split_list(all_args[i].substr(11));
        else
            argv.push_back(all_args[i]);
    }
    Args args(argv, {"--json", "--images", "--orthographic", "--validation"});
    Scene scene = scene_from_args(args);
    bool as_json = args.flag("--json"), per_image = args.flag("--images");
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    const ContextOptions co = context_options(args, scene);
    args.finish();

    VulkanContext ctx(co);
    WorkerPool pool(scene.render.threads);
    PreparedScene prepared = prepare_scene(scene, pool, {ctx.max_image_dim_3d(), false});
    MemoryReport report = memory_report(ctx, prepared, encodings);
    std::cout << (as_json ? memory_report_json(report) : memory_report_text(report, per_image));
    const std::string text = memory_report_csv(report);
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        // The CSV has neither the budget nor the volumes' names: the script gets them here.
        std::vector<std::string> extra = {"--machine", machine_description() + "; device " + report.device};
        if (report.budget) extra.insert(extra.end(), {"--budget", std::to_string(*report.budget)});
        for (const auto& e : report.encodings)
            if (!e.renderable) extra.insert(extra.end(), {"--baseline", e.name});
        for (const auto& v : report.volumes)
            extra.push_back("--volume-name=" + std::filesystem::path(v.path).filename().string());
        PlotCsv data(csv, *plot, text);
        run_plot_script("memory", data.path(), *plot, extra);
    }
    return 0;
}

}  // namespace voltex

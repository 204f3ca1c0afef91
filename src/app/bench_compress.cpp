// voltex bench compress: encoder speed and error on real classified volumes, our three
// qualities against stb_dxt and libsquish (--peers), over thread counts.
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "classify/classify.h"
#include "codec/codec_benchmark.h"
#include "scene/prepared_scene.h"
#include "util/assets.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"

namespace voltex {
namespace {

struct Row {
    std::string volume, encoder;
    unsigned threads;
    CodecMeasurement m;
    double speedup = 1;
};

// The default data: the MRI brain and both CT volumes of ../shared/data, each through a preset.
std::vector<VolumeSpec> default_volumes() {
    std::vector<VolumeSpec> v(3);
    v[0].path = "/usr/share/mricron/templates/ch2better.nii.gz";
    v[0].tf = "mri-brain";
    const std::string data = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/";
    v[1].path = data + "engine.nii.gz";
    v[1].tf = asset_path("tf/engine.json");
    v[2].path = data + "CThead_256x256x113_int16be.raw.gz";
    v[2].raw = RawOptions{{256, 256, 113}, VoxelType::I16, true, {1, 1, 2}, 0};
    v[2].tf = "ct-bone";
    v[2].rescale_intercept = -1024;
    return v;
}

std::vector<unsigned> parse_threads(const std::string& s) {
    std::vector<unsigned> out;
    for (auto& t : split_list(s)) {
        char* end = nullptr;
        long n = std::strtol(t.c_str(), &end, 10);
        if (!end || *end || n < 1 || n > 1024) throw Error("--threads: '" + t + "' is not a thread count");
        out.push_back(unsigned(n));
    }
    return out;
}

std::string fmt(double v, int prec = 2) {
    if (std::isinf(v)) return "inf";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", prec, v);
    return b;
}

}  // namespace

int bench_compress(const CommandArgs& all) {
    // --threads and --quality take lists here; peel them off before the shared options.
    std::vector<unsigned> threads;
    for (unsigned t : {1u, 2u, 4u, 6u, 8u, 10u})
        if (t <= std::max(1u, std::thread::hardware_concurrency())) threads.push_back(t);
    std::vector<Bc3Quality> qualities = {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best};
    CommandArgs argv;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (all[i] == "--threads" && i + 1 < all.size()) {
            threads = parse_threads(all[++i]);
        } else if (all[i] == "--quality" && i + 1 < all.size()) {
            qualities.clear();
            for (auto& q : split_list(all[++i])) {
                auto p = parse_quality(q);
                if (!p) throw Error("--quality: '" + q + "' is not fast, balanced or best");
                qualities.push_back(*p);
            }
        } else {
            argv.push_back(all[i]);
        }
    }
    Args args(argv, {"--peers", "--orthographic"});
    bool peers = args.flag("--peers");
    auto repeats = args.count("--repeats", 1, 1000).value_or(5);
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    std::vector<VolumeSpec> volumes;
    if (!args.values("--volume").empty() || !args.positionals().empty()) {
        volumes = scene_from_args(args).volumes;
    } else {
        Scene ignored = scene_from_args(args);  // still validates and consumes shared options
        volumes = default_volumes();
        if (auto tf = args.value("--tf"))
            for (auto& v : volumes) v.tf = *tf;
    }
    args.finish();
    if (peers && !peers_available())
        throw Error("--peers: this build has no stb_dxt/libsquish (install libstb-dev libsquish-dev, rebuild)");

    std::cout << "voltex bench compress\n" << machine_description() << "\n"
              << "median of " << repeats << " runs after one warm-up; time excludes reading and classification\n\n";
    std::vector<Row> rows;
    WorkerPool classify_pool;
    for (const VolumeSpec& spec : volumes) {
        Scene one;
        one.volumes = {spec};
        one.volumes[0].encoding = Encoding::Rgba8;
        PreparedScene prepared = prepare_scene(one, classify_pool, {65536, false});
        const RgbaVolume& rgba = prepared.volumes[0].textures.rgba;
        std::string name = std::filesystem::path(spec.path).filename().string();
        std::cout << name << ": " << rgba.dims[0] << "x" << rgba.dims[1] << "x" << rgba.dims[2] << ", TF "
                  << std::filesystem::path(prepared.volumes[0].textures.tf.name).filename().string() << "\n";
        for (Bc3Quality q : qualities) {
            double one_thread = 0;
            for (unsigned t : threads) {
                Row r{name, quality_name(q), t, measure_codec(rgba, q, t, int(repeats))};
                if (t == threads.front()) one_thread = r.m.seconds_median;  // speed-up over the first count (1 by default)
                r.speedup = one_thread > 0 ? one_thread / r.m.seconds_median : 1;
                rows.push_back(r);
            }
        }
        if (peers)
            for (PeerEncoder p : {PeerEncoder::StbNormal, PeerEncoder::StbHighQual, PeerEncoder::SquishRangeFit,
                                  PeerEncoder::SquishClusterFit})
                rows.push_back({name, peer_name(p), 1, measure_codec(rgba, p, 1, int(repeats))});
    }

    std::ostringstream table, csv_text;
    char line[512];
    std::snprintf(line, sizeof line, "%-34s %-16s %7s %10s %9s %8s %8s %8s %8s %10s %6s %7s\n", "volume", "encoder",
                  "threads", "seconds", "Mvox/s", "speedup", "PSNR rgb", "alpha", "rgba", "rgba n-c", "max", "fast%");
    table << line;
    csv_text << "volume,encoder,threads,seconds_median,mvoxels_per_s,speedup,psnr_rgb,psnr_alpha,psnr_rgba,"
                "psnr_rgba_nonconst,max_error,fast_path_share\n";
    for (const Row& r : rows) {
        std::snprintf(line, sizeof line, "%-34s %-16s %7u %10.4f %9.1f %8.2f %8s %8s %8s %10s %6d %6.1f%%\n",
                      r.volume.c_str(), r.encoder.c_str(), r.threads, r.m.seconds_median, r.m.mvoxels_per_s,
                      r.speedup, fmt(r.m.psnr_rgb).c_str(), fmt(r.m.psnr_alpha).c_str(), fmt(r.m.psnr_rgba).c_str(),
                      fmt(r.m.psnr_rgba_nonconst).c_str(), r.m.max_error, 100 * r.m.fast_path_share);
        table << line;
        csv_text << r.volume << "," << r.encoder << "," << r.threads << "," << r.m.seconds_median << ","
                 << r.m.mvoxels_per_s << "," << r.speedup << "," << r.m.psnr_rgb << "," << r.m.psnr_alpha << ","
                 << r.m.psnr_rgba << "," << r.m.psnr_rgba_nonconst << "," << r.m.max_error << ","
                 << r.m.fast_path_share << "\n";
    }
    std::cout << "\n" << table.str();
    const std::string text = "# " + machine_description() + "\n" + csv_text.str();
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        PlotCsv data(csv, *plot, text);
        const std::vector<std::string> machine = {"--machine", machine_description()};
        run_plot_script("compress-time", data.path(), *plot, machine);
        run_plot_script("compress-psnr", data.path(), with_suffix(*plot, "psnr"), machine);
        std::cout << "plots: " << *plot << ", " << with_suffix(*plot, "psnr") << "\n";
    }
    return 0;
}

}  // namespace voltex

// voltex bench prepare [SCENE.json ...] [--threads 1,2,4,8,16] [--repeats N] [--csv F] [--plot F.png]
//
// How the whole front end scales with threads: prepare_scene (read and gunzip, crop and
// resample, classify or window, encode every brick) timed per stage, median of --repeats
// runs at each thread count (interleaved), the speed-up against the first count. Thread counts above the
// machine's are run too (and marked), so the same command gives a curve on any machine.
// Default scenes: the MRI brain and the four-volume comparison scene.
//
// Textures made slab by slab go where `voltex render` puts them: through a ring of two
// reused slots, as into the device's staging ring (without the device's copy), so no
// encoded texture is held on the host. --host-textures keeps every brick's bytes on the
// host instead, as the viewer does (it re-encodes and uploads in the background).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "codec/texture_sink.h"
#include "scene/prepared_scene.h"
#include "scene/scene.h"
#include "util/assets.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"

namespace voltex {
namespace {

// The staging ring of a streamed upload without the device: two slots written in turn and
// let go. The slots grow to the largest slab and are kept, as the ring's are.
class RingSink final : public TextureSink {
public:
    void begin(Encoding, const std::array<uint32_t, 3>&, const std::string&) override {}
    uint8_t* room(uint32_t, uint32_t, std::size_t bytes) override {
        std::vector<uint8_t>& slot = slots_[next_];
        next_ ^= 1;
        if (slot.size() < bytes) slot.resize(bytes);
        return slot.data();
    }
    void put() override {}
    void end() override {}
    void drop() override {}

private:
    std::vector<uint8_t> slots_[2];
    unsigned next_ = 0;
};

}  // namespace

int bench_prepare(const CommandArgs& all) {
    std::vector<unsigned> threads;
    CommandArgs argv;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (all[i] == "--threads" && i + 1 < all.size()) threads = parse_threads(all[++i]);
        else argv.push_back(all[i]);
    }
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    if (threads.empty())
        for (unsigned t : {1u, 2u, 4u, 8u, 16u})
            if (t <= cores) threads.push_back(t);
    Args args(argv, {"--host-textures"});
    std::vector<std::string> scenes = args.positionals();
    const unsigned repeats = args.count("--repeats", 1, 100).value_or(3);
    const bool host_textures = args.flag("--host-textures");
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    args.finish();
    if (scenes.empty()) scenes = {asset_path("scenes/mri_brain.json"), asset_path("scenes/four_volumes.json")};

    const std::string machine = machine_description();
    std::cout << "voltex bench prepare\n" << machine << "\nmedian of " << repeats
              << " runs at each thread count; read = read, gunzip, crop and resample; textures "
              << (host_textures ? "kept on the host (--host-textures)" : "streamed through a ring of two slots")
              << "\n\n";
    std::ostringstream csv_text;
    csv_text << "scene,threads,repeat,read_ms,classify_ms,encode_ms,total_ms\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-24s %7s %9s %9s %9s %9s %8s\n", "scene", "threads", "read ms", "classify",
                  "encode", "total", "speed-up");
    std::cout << line;
    for (const std::string& path : scenes) {
        const Scene scene = load_scene_file(path);
        const std::string name = std::filesystem::path(path).stem().string();
        // Repeats interleaved across the thread counts (1, 2, ..., 1, 2, ...), so drift in
        // a shared machine's load falls on every count alike, not on the last ones.
        std::vector<std::unique_ptr<WorkerPool>> pools;
        for (unsigned t : threads) pools.push_back(std::make_unique<WorkerPool>(t));
        struct Times {
            std::vector<double> read, classify, encode, total;
        };
        std::vector<Times> times(threads.size());
        for (unsigned r = 0; r < repeats; ++r)
            for (std::size_t k = 0; k < threads.size(); ++k) {
                const auto t0 = std::chrono::steady_clock::now();
                RingSink ring;
                PrepareOptions options{4096, true};
                if (!host_textures) options.sink = &ring;
                const PreparedScene p = prepare_scene(scene, *pools[k], options);
                Times& m = times[k];
                m.total.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                m.read.push_back(p.times.read_ms);
                m.classify.push_back(p.times.classify_ms);
                m.encode.push_back(p.times.encode_ms);
                csv_text << name << "," << threads[k] << "," << r << "," << m.read.back() << "," << m.classify.back()
                         << "," << m.encode.back() << "," << m.total.back() << "\n";
            }
        const double first_total = median(times.front().total);
        for (std::size_t k = 0; k < threads.size(); ++k) {
            const Times& m = times[k];
            const double total = median(m.total);
            std::snprintf(line, sizeof line, "%-24s %7u %9.1f %9.1f %9.1f %9.1f %7.2fx%s\n", name.c_str(), threads[k],
                          median(m.read), median(m.classify), median(m.encode), total, first_total / total,
                          threads[k] > cores ? " (more threads than cores)" : "");
            std::cout << line << std::flush;
        }
    }
    const std::string text = "# " + machine + "\n" + csv_text.str();
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        PlotCsv data(csv, *plot, text);
        run_plot_script("prepare", data.path(), *plot, {"--machine", machine});
    }
    return 0;
}

}  // namespace voltex

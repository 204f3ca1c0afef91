// Micro-benchmark of trilinear resampling on the pool: the CT head (16-bit, ../shared/data;
// skipped without it) to 640x640x565, as assets/scenes/four_volumes.json resamples it; the
// output's allocation and first touch included, as a prepare pays them.
//
//   build/voltex_microbench --benchmark_filter=Resample
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "util/worker_pool.h"
#include "volume/read_volume.h"
#include "volume/resample.h"

namespace {

const voltex::Volume* ct_head() {
    static const voltex::Volume v = [] {
        const std::string path = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/CThead_256x256x113_int16be.raw.gz";
        if (!std::filesystem::exists(path)) return voltex::Volume{};
        voltex::ReadOptions o;
        o.raw = voltex::RawOptions{{256, 256, 113}, voltex::VoxelType::I16, true, {1, 1, 2}, 0};
        return voltex::read_volume(path, o);
    }();
    return v.voxel_count() > 1 ? &v : nullptr;
}

void BM_ResampleCtHead(benchmark::State& state) {
    const voltex::Volume* v = ct_head();
    if (!v) return state.SkipWithError("no CT head in ../shared/data");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voltex::resample_trilinear(*v, {640, 640, 565}, &pool));
}
BENCHMARK(BM_ResampleCtHead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

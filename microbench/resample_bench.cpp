// Micro-benchmark of trilinear resampling on the pool: the CT head (16-bit, ../shared/data;
// skipped without it) to 640x640x565, as assets/scenes/four_volumes.json resamples it; the
// output's allocation and first touch included, as a prepare pays them.
//
//   build/voltex_microbench --benchmark_filter=Resample
#include <benchmark/benchmark.h>

#include "bench_volumes.h"
#include "util/worker_pool.h"
#include "volume/resample.h"

namespace {

void BM_ResampleCtHead(benchmark::State& state) {
    const voltex::Volume* v = voltex::bench::ct_head();
    if (!v) return state.SkipWithError("no CT head in ../shared/data");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voltex::resample_trilinear(*v, {640, 640, 565}, &pool));
}
BENCHMARK(BM_ResampleCtHead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

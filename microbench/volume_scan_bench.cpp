// Micro-benchmarks of the whole-volume scans a scalar prepare makes before encoding, on the
// MRI brain (mricron-data; skipped without it): the value range (serial and on the pool)
// and the occupancy summary (value range per 4^3 block).
//
//   build/voltex_microbench --benchmark_filter=Scan
#include <benchmark/benchmark.h>

#include "bench_volumes.h"
#include "scene/occupancy.h"
#include "util/worker_pool.h"

namespace {

const voltex::Volume* mri() { return voltex::bench::mri_brain(); }

void BM_ScanValueRange(benchmark::State& state) {
    const voltex::Volume* v = mri();
    if (!v) return state.SkipWithError("no MRI brain (apt-get install mricron-data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voltex::value_range(*v, state.range(0) > 1 ? &pool : nullptr));
}
BENCHMARK(BM_ScanValueRange)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ScanOccupancySummary(benchmark::State& state) {
    const voltex::Volume* v = mri();
    if (!v) return state.SkipWithError("no MRI brain (apt-get install mricron-data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voltex::summarise_values(*v, pool));
}
BENCHMARK(BM_ScanOccupancySummary)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

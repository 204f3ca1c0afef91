// Micro-benchmarks of the scalar texels (classify/scalar_fields.h), whole volumes at 1 and 2
// threads: quantising to 8 bits over the scalar window (r8 and bc4 are these bytes) on the
// 16-bit CT head (a 65,536-entry table) and the 8-bit MRI brain, and bc3-gradient's texels
// (central-difference gradient and scalar) on the CT head.
//
//   build/voltex_microbench --benchmark_filter='Quantise|GradientTexels'
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_volumes.h"
#include "classify/scalar_fields.h"
#include "util/worker_pool.h"

namespace {

void quantise_whole(benchmark::State& state, const voltex::Volume* v) {
    if (!v) return state.SkipWithError("volume missing (mricron-data, ../shared/data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    const voltex::ValueRange range = voltex::value_range(*v, &pool);
    const voltex::ScalarWindow w{double(range.min), double(range.max) > double(range.min) ? double(range.max) : double(range.min) + 1};
    std::vector<uint8_t> out(v->voxel_count());
    const voltex::Region all{{0, 0, 0}, v->dims};
    for (auto _ : state) {
        voltex::quantise_region_8bit(*v, all, w, pool, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(v->voxel_count()));
}

void BM_GradientTexelsCtHead(benchmark::State& state) {
    const voltex::Volume* v = voltex::bench::ct_head();
    if (!v) return state.SkipWithError("no CT head in ../shared/data");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    const voltex::ValueRange range = voltex::value_range(*v, &pool);
    const voltex::ScalarWindow w{double(range.min), double(range.max)};
    const double scale = voltex::gradient_scale(*v, range);
    const voltex::Region all{{0, 0, 0}, v->dims};
    for (auto _ : state) benchmark::DoNotOptimize(voltex::gradient_texels(*v, all, w, range, scale, pool));
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(v->voxel_count()));
}
BENCHMARK(BM_GradientTexelsCtHead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_QuantiseCtHead(benchmark::State& state) { quantise_whole(state, voltex::bench::ct_head()); }
void BM_QuantiseMriBrain(benchmark::State& state) { quantise_whole(state, voltex::bench::mri_brain()); }
BENCHMARK(BM_QuantiseCtHead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_QuantiseMriBrain)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// Micro-benchmarks of the TF tables a scalar encoding needs (Google Benchmark): the 1-D table
// and the 256x256 pre-integration table, rebuilt whenever the TF or the slice spacing
// changes; the target is under 50 ms for the 2-D table on one core.
//
//   build/voltex_microbench --benchmark_filter=Table
#include <benchmark/benchmark.h>

#include "classify/tf_tables.h"
#include "classify/transfer_function.h"

namespace {

void BM_TfTable(benchmark::State& state) {
    const voltex::TransferFunction tf = voltex::load_transfer_function("ct-bone");
    for (auto _ : state)
        benchmark::DoNotOptimize(voltex::make_tf_table(tf, {-1024, 3071}, {-1024, 3071}));
}
BENCHMARK(BM_TfTable)->Unit(benchmark::kMillisecond);

void BM_PreintegrationTable(benchmark::State& state) {
    const voltex::TransferFunction tf = voltex::load_transfer_function("ct-bone");
    const voltex::TfTable table = voltex::make_tf_table(tf, {-1024, 3071}, {-1024, 3071});
    voltex::WorkerPool pool(unsigned(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voltex::make_preintegration_table(table, 0.5, pool));
}
BENCHMARK(BM_PreintegrationTable)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

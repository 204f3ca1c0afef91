// Classification of the MRI brain as the pre-classified encodings do it, slab by slab (about
// 4 Mi voxels, whole slices) with one set of slab buffers: straight colour (bc3), premultiplied
// (rgba8), and the occupancy summary from classified opacity.
//   build/voltex_microbench --benchmark_filter=Classify
#include <benchmark/benchmark.h>

#include "bench_volumes.h"
#include "classify/classify.h"
#include "scene/occupancy.h"
#include "scene/slab_encoding.h"
#include "util/worker_pool.h"

namespace {

const voltex::Volume* mri() { return voltex::bench::mri_brain(); }

// Runs `slab(region)` over the volume in slabs of whole slices (kSlabVoxels), as slab_encoding does.
template <typename Slab>
void by_slabs(const voltex::Volume& v, Slab slab) {
    const uint32_t slices = std::max<uint32_t>(1, uint32_t(voltex::kSlabVoxels / (std::size_t(v.dims[0]) * v.dims[1])));
    for (uint32_t z = 0; z < v.dims[2]; z += slices)
        slab(voltex::Region{{0, 0, z}, {v.dims[0], v.dims[1], std::min(slices, v.dims[2] - z)}});
}

void BM_ClassifyStraight(benchmark::State& state) {
    const voltex::Volume* v = mri();
    if (!v) return state.SkipWithError("no MRI brain (apt-get install mricron-data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    const voltex::TransferFunction tf = voltex::load_transfer_function("mri-brain");
    const voltex::ValueRange range = voltex::value_range(*v);
    voltex::StraightScratch scratch;
    for (auto _ : state)
        by_slabs(*v, [&](const voltex::Region& r) {
            benchmark::DoNotOptimize(voltex::classify_straight_region(*v, r, tf, range, pool, scratch).rgba.data());
        });
}
BENCHMARK(BM_ClassifyStraight)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClassifyPremultiplied(benchmark::State& state) {
    const voltex::Volume* v = mri();
    if (!v) return state.SkipWithError("no MRI brain (apt-get install mricron-data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    const voltex::TransferFunction tf = voltex::load_transfer_function("mri-brain");
    const voltex::ValueRange range = voltex::value_range(*v);
    voltex::RgbaVolume out;
    for (auto _ : state)
        by_slabs(*v, [&](const voltex::Region& r) {
            voltex::classify_region_into(*v, r, tf, range, pool, out);
            benchmark::DoNotOptimize(out.rgba.data());
        });
}
BENCHMARK(BM_ClassifyPremultiplied)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClassifyOccupancySummary(benchmark::State& state) {
    const voltex::Volume* v = mri();
    if (!v) return state.SkipWithError("no MRI brain (apt-get install mricron-data)");
    voltex::WorkerPool pool(unsigned(state.range(0)));
    const voltex::TransferFunction tf = voltex::load_transfer_function("mri-brain");
    const voltex::ValueRange range = voltex::value_range(*v);
    for (auto _ : state) benchmark::DoNotOptimize(voltex::summarise_classified(*v, tf, range, pool));
}
BENCHMARK(BM_ClassifyOccupancySummary)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

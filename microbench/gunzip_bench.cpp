// Micro-benchmarks of reading .gz volumes: libdeflate (Inflater::Auto) against zlib's
// streaming inflate (Inflater::Zlib), the compressed bytes already in memory, on the real
// volumes the readers see. Volumes that are not on this machine are skipped.
//
//   build/voltex_microbench --benchmark_filter=Gunzip
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "volume/file_bytes.h"

namespace {

struct GzFile {
    const char* name;
    std::string path;
};

std::vector<GzFile> gz_files() {
    const std::string shared = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/";
    return {{"mri_brain", "/usr/share/mricron/templates/ch2better.nii.gz"},
            {"ct_head_i16", shared + "CThead_256x256x113_int16be.raw.gz"},
            {"engine_ct", shared + "engine.nii.gz"},
            {"stroke_t2", shared + "stroke_T2.nii.gz"}};
}

void BM_Gunzip(benchmark::State& state, std::string path, voltex::Inflater inflater) {
    if (!std::filesystem::exists(path)) {
        state.SkipWithError(("missing " + path).c_str());
        return;
    }
    const std::vector<uint8_t> gz = voltex::read_file_bytes(path, std::size_t(1) << 31, voltex::Gunzip::Never);
    std::size_t out = 0;
    for (auto _ : state) {
        voltex::BytesPrefix p = voltex::gunzip_prefix(gz, std::size_t(1) << 34, path, inflater);
        out = p.bytes.size();
        benchmark::DoNotOptimize(p.bytes.data());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(out));  // uncompressed bytes/s
    state.counters["MB"] = double(out) / 1e6;
}

const bool registered = [] {
    for (const GzFile& f : gz_files()) {
        benchmark::RegisterBenchmark((std::string("BM_Gunzip/zlib/") + f.name).c_str(), BM_Gunzip, f.path,
                                     voltex::Inflater::Zlib)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark((std::string("BM_Gunzip/libdeflate/") + f.name).c_str(), BM_Gunzip, f.path,
                                     voltex::Inflater::Auto)
            ->Unit(benchmark::kMillisecond);
    }
    return true;
}();

}  // namespace

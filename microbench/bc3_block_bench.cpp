// Micro-benchmarks of the BC3 block kernels (Google Benchmark): one block encoded per quality
// and decoded, isolated from volume gathering and threads, to see a kernel change in ns/block.
// `voltex bench compress` measures whole volumes; this is for work on the kernels themselves.
//
//   build/voltex_microbench [--benchmark_filter=Encode]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "codec/bc3_block.h"

namespace {

using Block = std::array<uint8_t, 64>;

// Blocks that take the general path: a gradient between two random colours with a little
// noise, like classified tissue edges. Fixed seed, so runs compare.
std::vector<Block> general_blocks() {
    std::mt19937 rng(7);
    std::vector<Block> blocks(256);
    for (Block& b : blocks) {
        std::array<int, 8> ends;
        for (int& e : ends) e = int(rng() % 256);
        for (int t = 0; t < 16; ++t) {
            const int w = (t % 4 + t / 4) * 255 / 6;  // 0 at the top left, 255 at the bottom right
            for (int c = 0; c < 4; ++c) {
                int v = (ends[c] * (255 - w) + ends[4 + c] * w) / 255 + int(rng() % 9) - 4;
                b[std::size_t(t * 4 + c)] = uint8_t(std::clamp(v, 0, 255));
            }
        }
    }
    return blocks;
}

// Gray blocks as a grayscale TF makes them (straight colour): a gray ramp with a little
// noise, opacity rising with the gray level. They take the gray fit (bc3_gray_endpoints.h).
std::vector<Block> gray_blocks() {
    std::mt19937 rng(9);
    std::vector<Block> blocks(256);
    for (Block& b : blocks) {
        const int lo = int(rng() % 200), span = 4 + int(rng() % 52);
        for (int t = 0; t < 16; ++t) {
            const int w = (t % 4 + t / 4) * span / 6;
            const int v = std::clamp(lo + w + int(rng() % 5) - 2, 0, 255);
            for (int c = 0; c < 3; ++c) b[std::size_t(t * 4 + c)] = uint8_t(v);
            b[std::size_t(t * 4 + 3)] = uint8_t(1 + v / 16);
        }
    }
    return blocks;
}

void encode_blocks(benchmark::State& state, const std::vector<Block>& blocks) {
    const auto q = static_cast<voltex::Bc3Quality>(state.range(0));
    uint8_t out[16];
    std::size_t i = 0;
    for (auto _ : state) {
        voltex::encode_bc3_block(blocks[i++ % blocks.size()].data(), out, q);
        benchmark::DoNotOptimize(out);
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.SetLabel(voltex::quality_name(q));
}

void BM_EncodeBc3Block(benchmark::State& state) { encode_blocks(state, general_blocks()); }
BENCHMARK(BM_EncodeBc3Block)
    ->Arg(int(voltex::Bc3Quality::Fast))
    ->Arg(int(voltex::Bc3Quality::Balanced))
    ->Arg(int(voltex::Bc3Quality::Best));

void BM_EncodeBc3GrayBlock(benchmark::State& state) { encode_blocks(state, gray_blocks()); }
BENCHMARK(BM_EncodeBc3GrayBlock)
    ->Arg(int(voltex::Bc3Quality::Fast))
    ->Arg(int(voltex::Bc3Quality::Balanced))
    ->Arg(int(voltex::Bc3Quality::Best));

void BM_DecodeBc3Block(benchmark::State& state) {
    std::vector<std::array<uint8_t, 16>> encoded;
    for (const Block& b : general_blocks()) {
        encoded.emplace_back();
        voltex::encode_bc3_block(b.data(), encoded.back().data(), voltex::Bc3Quality::Balanced);
    }
    uint8_t out[64];
    std::size_t i = 0;
    for (auto _ : state) {
        voltex::decode_bc3_block(encoded[i++ % encoded.size()].data(), out);
        benchmark::DoNotOptimize(out);
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
}
BENCHMARK(BM_DecodeBc3Block);

}  // namespace

BENCHMARK_MAIN();

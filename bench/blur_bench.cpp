// blur_cost: one Gaussian blur of a 1920 x 1080 float RGBA layer (its output clipped to the frame,
// so every sigma writes the same pixels), at sigma 2 to 32, by the sampled kernel, the recursive
// filter and Auto (what Blur and AlphaSimplify run: sampled below sigma 4, recursive from 4).
//
//   build/release/bench/kage_bench --benchmark_filter=blur_cost
#include "core/gaussian.h"

#include <benchmark/benchmark.h>

namespace {

void blurCost(benchmark::State& state, kage::GaussianMethod method)
{
    const double sigma = double(state.range(0));
    const kage::Box2i frame{0, 0, 1920, 1080};
    kage::Image img(frame, frame);
    for (int y = 0; y < 1080; ++y)
        for (int x = 0; x < 1920; ++x) img.pixel(x, y)[3] = float((x / 64 + y / 64) & 1);
    for (auto _ : state) benchmark::DoNotOptimize(kage::gaussianBlur(img, sigma, frame, method));
    state.counters["sigma"] = sigma;
}

} // namespace

BENCHMARK_CAPTURE(blurCost, sampled, kage::GaussianMethod::Sampled)->Name("blur_cost/sampled")->Arg(2)->Arg(4)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(blurCost, recursive, kage::GaussianMethod::Recursive)->Name("blur_cost/recursive")->Arg(2)->Arg(4)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(blurCost, auto, kage::GaussianMethod::Auto)->Name("blur_cost/auto")->Arg(2)->Arg(4)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

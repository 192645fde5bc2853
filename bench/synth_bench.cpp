// Synthetic field rendering at 640x360: images per second, scene sampling,
// ray casting, objects, camera effects and ground truth included (file
// writing not). The goal is >= 50 images/s on 2 cores.
#include <benchmark/benchmark.h>

#include "agronav/threading.hpp"
#include "agronav/tools/synth.hpp"

namespace agronav {
namespace {

void BM_RenderSyntheticField(benchmark::State& state) {
  ConfigureThreads(static_cast<int>(state.range(1)));
  const Preset preset = static_cast<Preset>(state.range(0));
  std::uint32_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(RenderFieldScene(SampleScene(preset, {640, 360}, seed++)));
  state.counters["images/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderSyntheticField)
    ->ArgNames({"preset", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace agronav

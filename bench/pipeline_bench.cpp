// Classical pipeline speed at 640x360 (median over repetitions):
//   build/bin/agronav_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true
// Stages are measured apart so that a regression points at its stage; the
// whole-frame case is the number to compare against a camera's frame period.
#include <benchmark/benchmark.h>

#include "agronav/classes.hpp"
#include "agronav/classical.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/synth.hpp"

namespace agronav {
namespace {

const RenderedField& Field() {
  static const RenderedField field = [] {
    FieldScene scene;
    scene.size = {640, 360};
    scene.camera.yaw_deg = 3;
    return RenderFieldScene(scene);
  }();
  return field;
}

void BM_ExcessGreenSegmentation(benchmark::State& state) {
  ConfigureThreads(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(SegmentExcessGreen(Field().image, {}));
}
BENCHMARK(BM_ExcessGreenSegmentation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_CropRowDetection(benchmark::State& state) {
  const cv::Mat mask = Field().labels == agroscapes::kCrop;
  for (auto _ : state) benchmark::DoNotOptimize(DetectCropRows(mask, {}));
}
BENCHMARK(BM_CropRowDetection)->Unit(benchmark::kMillisecond);

void BM_ClassicalPipelineFrame(benchmark::State& state) {
  ConfigureThreads(static_cast<int>(state.range(0)));
  PipelineOptions options;
  options.method = Method::kClassical;
  const Pipeline pipeline{options};
  for (auto _ : state) benchmark::DoNotOptimize(pipeline.Process(Field().image));
}
BENCHMARK(BM_ClassicalPipelineFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace agronav



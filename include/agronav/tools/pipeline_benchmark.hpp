// The whole frame as `run` processes it, timed per stage on real frames:
// `agronav bench pipeline`. Frames are decoded and brought to each size
// before the clock starts (decoding is the camera driver's cost, not ours).
#pragma once

#include <string>
#include <vector>

#include "agronav/geometry.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/tools/operator_profile.hpp"

namespace agronav {

struct PipelineBenchmarkOptions {
  std::string input;  // a directory of frames, a video or an image (frame_source.hpp)
  int frames = 100;   // timed frames per size: the first `frames` of the input, cycled if it has fewer
  int warmup = 5;     // untimed frames first, per size
  std::vector<ImageSize> sizes = {{640, 360}, {1280, 720}};
  bool profile = false;  // also the operators' self times at each size (libtorch's profiler)
  PipelineOptions pipeline;

  void Validate() const;  // throws ConfigError
};

struct StageStatistics {
  double median_ms = 0, p90_ms = 0;
};

struct PipelineBenchmarkRow {
  ImageSize size;
  int frames = 0;
  StageStatistics segmentation, lines, total;
  double frames_per_second = 0;  // 1000 / median total
  int with_lane = 0;             // frames whose lane was found
  std::vector<OperatorTime> operators;  // slowest first, per frame; with `profile` only
};

std::vector<PipelineBenchmarkRow> RunPipelineBenchmark(const PipelineBenchmarkOptions& options);

}  // namespace agronav

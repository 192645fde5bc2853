// `agronav bench lines`: the Deep Hough Transform operator per pyramid level
// (forward and backward) and whole line networks per backbone, as medians
// over repeated runs in one process.
#pragma once

#include <string>
#include <vector>

#include "agronav/geometry.hpp"

namespace agronav {

struct LineBenchmarkOptions {
  int repeats = 10;      // timed runs per case (after 2 warm-up runs)
  bool training = true;  // also time Adam steps, batch 8
  bool bfloat16 = true;  // also time inference in bf16 (precision.hpp)
  std::vector<std::string> backbones;  // empty: all
  ImageSize input{400, 400};
  int numangle = 100, numrho = 100;
};

struct DhtLevelTiming {
  std::string level;  // p2..p5
  int height = 0, width = 0, channels = 0, numrho = 0;
  double forward_ms = 0, backward_ms = 0;  // batch 1
};

struct LineBenchmarkRow {
  std::string backbone;
  long long parameters = 0;
  double ms_per_frame = 0;      // inference, batch 1, BatchNorm folded, NHWC, decoding included
  double dht_forward_ms = 0;    // the four levels' forward voting, batch 1
  double dht_share = 0;         // dht_forward_ms / ms_per_frame
  double ms_per_frame_bf16 = 0;  // the same in bf16, voting in float32 (0 when not measured)
  double train_images_per_second = 0;  // batch 8 (0 when not measured)
  std::vector<DhtLevelTiming> levels;
};

std::vector<LineBenchmarkRow> RunLineBenchmark(const LineBenchmarkOptions& options);

}  // namespace agronav

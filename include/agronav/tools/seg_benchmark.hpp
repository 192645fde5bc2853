// `agronav bench seg`: inference and training speed of every segmentation
// architecture, as medians over repeated runs in one process.
#pragma once

#include <string>
#include <vector>

#include "agronav/precision.hpp"
#include "agronav/tools/operator_profile.hpp"

namespace agronav {

struct SegBenchmarkOptions {
  int repeats = 10;        // timed runs per case (after 2 warm-up runs)
  bool training = true;    // also time SGD steps at 256x256, batch 8
  bool bfloat16 = true;    // also time inference in bf16 (precision.hpp)
  bool int8 = true;        // also time int8 where the network has int8 layers, calibrated on the timed input
  std::vector<std::string> architectures;  // empty: all
  bool profile = false;    // also profile the operators at 640x360
};

struct SegBenchmarkRow {
  std::string architecture;
  long long parameters = 0;
  double ms_640x360 = 0;   // median inference, batch 1, BatchNorm folded, NHWC
  double ms_1280x720 = 0;
  double ms_640x360_bf16 = 0, ms_1280x720_bf16 = 0;  // the same in bf16 (0 when not measured)
  double ms_640x360_int8 = 0, ms_1280x720_int8 = 0;  // the same in int8 (0 when not measured)
  double train_images_per_second = 0;  // 256x256, batch 8 (0 when not measured)
  // The precisions measured, in order, and with `profile` their operators at 640x360.
  std::vector<Precision> precisions;
  std::vector<std::vector<OperatorTime>> profiles;
};

std::vector<SegBenchmarkRow> RunSegBenchmark(const SegBenchmarkOptions& options);

}  // namespace agronav

#include "agronav/tools/seg_benchmark.hpp"

#include <algorithm>

#include "core/median_time.hpp"
#include "nn/layers.hpp"
#include "models/seg/nn/networks.hpp"

namespace agronav {

std::vector<SegBenchmarkRow> RunSegBenchmark(const SegBenchmarkOptions& options) {
  std::vector<SegBenchmarkRow> rows;
  const std::vector<std::string> architectures =
      options.architectures.empty() ? nn::SegArchitectures() : options.architectures;
  for (const std::string& architecture : architectures) {
    SegBenchmarkRow row;
    row.architecture = architecture;
    torch::manual_seed(0);
    if (options.training) {
      auto train_net = nn::MakeSegNetwork(architecture, 8);
      nn::ToChannelsLast(*train_net);
      train_net->train();
      torch::optim::SGD sgd(train_net->parameters(), torch::optim::SGDOptions(0.01).momentum(0.9).weight_decay(5e-4));
      const torch::Tensor x = torch::randn({8, 3, 256, 256}).contiguous(at::MemoryFormat::ChannelsLast);
      const torch::Tensor y = torch::randint(0, 8, {8, 256, 256}, torch::kLong);
      const double ms = MedianMs(std::max(3, options.repeats / 2), [&] {
        sgd.zero_grad();
        nn::SegTrainingLoss(*train_net, x, y).backward();
        sgd.step();
      });
      row.train_images_per_second = 8 * 1000.0 / ms;
    }
    // One network per precision, timed in turn, to class indices at the
    // input's size as LearnedSegmenter computes them.
    std::vector<std::shared_ptr<nn::SegNetwork>> nets;
    for (Precision precision : {Precision::kFloat32, Precision::kBFloat16, Precision::kInt8}) {
      if ((precision == Precision::kBFloat16 && !options.bfloat16) || (precision == Precision::kInt8 && !options.int8))
        continue;
      auto net = nn::MakeSegNetwork(architecture, 8);
      if (precision == Precision::kInt8) {
        if (nn::Int8Ranges(*net).empty()) continue;  // no int8 layers
        // Calibrated in float32 on an input like the timed ones.
        nn::PrepareForInference(*net, true, true, Precision::kFloat32);
        const nn::CalibrationRecorder recording;
        torch::InferenceMode inference;
        nn::LabelsAt(*net, torch::randn({1, 3, 360, 640}).contiguous(at::MemoryFormat::ChannelsLast), {360, 640});
      }
      nn::PrepareForInference(*net, true, true, precision);
      nets.push_back(net);
      row.precisions.push_back(precision);
    }
    for (const auto& p : nets.front()->parameters()) row.parameters += p.numel();  // folding keeps them all
    torch::InferenceMode inference;
    for (const int h : {360, 720}) {
      const int w = h * 16 / 9;
      const torch::Tensor x = torch::randn({1, 3, h, w}).contiguous(at::MemoryFormat::ChannelsLast);
      std::vector<std::function<void()>> runs;
      for (const auto& net : nets) {
        const torch::Tensor input = x.to(nn::WeightType(*net));
        runs.push_back([net, input, h, w] { nn::LabelsAt(*net, input, {h, w}); });
      }
      const std::vector<double> ms = InterleavedMedianMs(options.repeats, runs);
      for (size_t i = 0; i < ms.size(); ++i) {
        const Precision precision = row.precisions[i];
        double* cell = precision == Precision::kFloat32    ? (h == 360 ? &row.ms_640x360 : &row.ms_1280x720)
                       : precision == Precision::kBFloat16 ? (h == 360 ? &row.ms_640x360_bf16 : &row.ms_1280x720_bf16)
                                                           : (h == 360 ? &row.ms_640x360_int8 : &row.ms_1280x720_int8);
        *cell = ms[i];
      }
      if (options.profile && h == 360)
        for (const auto& run : runs) row.profiles.push_back(ProfileOperators(options.repeats, run));
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace agronav

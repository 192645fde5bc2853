#include "agronav/seg_benchmark.hpp"

#include <algorithm>

#include "../core/median_time.hpp"
#include "nn/layers.hpp"
#include "nn/networks.hpp"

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
    for (Precision precision : {Precision::kFloat32, Precision::kBFloat16}) {
      if (precision == Precision::kBFloat16 && !options.bfloat16) break;
      nets.push_back(nn::MakeSegNetwork(architecture, 8));
      nn::PrepareForInference(*nets.back(), true, true, precision);
    }
    for (const auto& p : nets.front()->parameters()) row.parameters += p.numel();  // folding keeps them all
    torch::InferenceMode inference;
    for (const auto& [h, w, fp32, bf16] : {std::tuple<int, int, double*, double*>{360, 640, &row.ms_640x360, &row.ms_640x360_bf16},
                                          {720, 1280, &row.ms_1280x720, &row.ms_1280x720_bf16}}) {
      const torch::Tensor x = torch::randn({1, 3, h, w}).contiguous(at::MemoryFormat::ChannelsLast);
      std::vector<std::function<void()>> runs;
      for (const auto& net : nets) {
        const torch::Tensor input = x.to(nn::WeightType(*net));
        runs.push_back([net, input, h = h, w = w] { nn::LabelsAt(*net, input, {h, w}); });
      }
      const std::vector<double> ms = InterleavedMedianMs(options.repeats, runs);
      *fp32 = ms[0];
      if (ms.size() > 1) *bf16 = ms[1];
      if (options.profile && h == 360)
        for (const auto& run : runs) row.profiles.push_back(ProfileOperators(options.repeats, run));
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace agronav

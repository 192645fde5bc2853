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
    auto net = nn::MakeSegNetwork(architecture, 8);
    for (const auto& p : net->parameters()) row.parameters += p.numel();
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
    nn::PrepareForInference(*net, true, true);
    torch::InferenceMode inference;
    for (const auto& [h, w, out] : {std::tuple<int, int, double*>{360, 640, &row.ms_640x360}, {720, 1280, &row.ms_1280x720}}) {
      const torch::Tensor x = torch::randn({1, 3, h, w}).contiguous(at::MemoryFormat::ChannelsLast);
      *out = MedianMs(options.repeats, [&] { net->forward(x).argmax(1); });
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace agronav

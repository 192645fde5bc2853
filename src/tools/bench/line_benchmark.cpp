#include "agronav/tools/line_benchmark.hpp"

#include <opencv2/core.hpp>

#include "agronav/hough_space.hpp"
#include "core/median_time.hpp"
#include "nn/layers.hpp"
#include "models/lines/line_model_file.hpp"
#include "models/lines/nn/deep_hough.hpp"

namespace agronav {
namespace {

// The DHT levels of a network: feature sizes from a pass of its backbone,
// channels and numrho as the network built its layers.
std::vector<DhtLevelTiming> TimeLevels(nn::LineNetworkImpl& network, const LineBenchmarkOptions& o) {
  torch::NoGradGuard no_grad;
  network.eval();
  const nn::FeaturePyramid maps = network.backbone().forward(torch::zeros({1, 3, o.input.height, o.input.width}));
  std::vector<DhtLevelTiming> levels;
  for (int i = 0; i < 4; ++i) {
    DhtLevelTiming t;
    t.level = "p" + std::to_string(i + 2);
    t.height = static_cast<int>(maps[i].size(2));
    t.width = static_cast<int>(maps[i].size(3));
    t.channels = network.dht_channels();
    t.numrho = network.level_numrho()[i];
    const nn::HoughVotingTable& table = nn::VotingTableFor(t.height, t.width, o.numangle, t.numrho);
    const torch::Tensor x = torch::randn({1, t.channels, t.height, t.width}).contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor dy = torch::randn({1, t.channels, o.numangle, t.numrho}).contiguous(at::MemoryFormat::ChannelsLast);
    t.forward_ms = MedianMs(o.repeats, [&] { nn::HoughVote(x, table); });
    t.backward_ms = MedianMs(o.repeats, [&] { nn::HoughVoteTranspose(dy, table); });
    levels.push_back(t);
  }
  return levels;
}

}  // namespace

std::vector<LineBenchmarkRow> RunLineBenchmark(const LineBenchmarkOptions& o) {
  std::vector<LineBenchmarkRow> rows;
  for (const std::string& backbone : o.backbones.empty() ? nn::LineBackbones() : o.backbones) {
    LineBenchmarkRow row;
    row.backbone = backbone;
    LineModelInfo info;
    info.backbone = backbone;
    info.numangle = o.numangle;
    info.numrho = o.numrho;
    info.input = o.input;
    torch::manual_seed(0);
    if (o.training) {
      LineModel train = MakeLineModel(info);
      nn::ToChannelsLast(*train.network);
      train.network->train();
      torch::optim::Adam adam(train.network->parameters(), torch::optim::AdamOptions(2e-4));
      const torch::Tensor x = torch::randn({8, 3, o.input.height, o.input.width}).contiguous(at::MemoryFormat::ChannelsLast);
      const torch::Tensor target = torch::rand({8, 1, o.numangle, o.numrho});
      const double ms = MedianMs(std::max(3, o.repeats / 3), [&] {
        adam.zero_grad();
        torch::nn::functional::binary_cross_entropy_with_logits(train.network->forward(x), target).backward();
        adam.step();
      });
      row.train_images_per_second = 8 * 1000.0 / ms;
    }
    LineModel model = MakeLineModel(info);
    row.parameters = model.info.parameters;
    row.levels = TimeLevels(*model.network, o);
    for (const DhtLevelTiming& t : row.levels) row.dht_forward_ms += t.forward_ms;
    // One network per precision, timed in turn, decoding included.
    std::vector<std::function<void()>> runs;
    const torch::Tensor x = torch::randn({1, 3, o.input.height, o.input.width}).contiguous(at::MemoryFormat::ChannelsLast);
    const HoughGrid grid = info.grid();
    for (Precision precision : {Precision::kFloat32, Precision::kBFloat16}) {
      if (precision == Precision::kBFloat16 && !o.bfloat16) break;
      nn::LineNetwork net = precision == Precision::kFloat32 ? model.network : MakeLineModel(info).network;
      nn::PrepareForInference(*net, true, true, precision);
      const torch::Tensor input = x.to(nn::WeightType(*net));
      runs.push_back([net = net.ptr(), input, grid, &o] {
        torch::InferenceMode inference;
        LinesFromHoughMap(ProbabilityMap(net->forward(input), 0), grid, {}, o.input);
      });
    }
    const std::vector<double> ms = InterleavedMedianMs(o.repeats, runs);
    row.ms_per_frame = ms[0];
    row.dht_share = row.dht_forward_ms / row.ms_per_frame;
    if (ms.size() > 1) row.ms_per_frame_bf16 = ms[1];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace agronav

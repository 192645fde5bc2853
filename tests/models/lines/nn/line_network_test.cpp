// The line networks: shapes, gradients, BatchNorm folding, model files.
#include "models/lines/nn/line_network.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/precision.hpp"
#include "nn_test_support.hpp"
#include "models/lines/line_model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

class EveryBackbone : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryBackbone, PyramidStridesAndChannels) {
  auto backbone = nn::MakeLineBackbone(GetParam());
  torch::NoGradGuard no_grad;
  backbone->eval();
  const nn::FeaturePyramid maps = backbone->forward(torch::zeros({1, 3, 400, 400}));
  const int os = backbone->output_stride();
  const int64_t expected[4] = {100, 50, 25, os == 16 ? 25 : 13};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(maps[i].size(1), backbone->channels()[i]) << i;
    EXPECT_EQ(maps[i].size(2), expected[i]) << i;
    EXPECT_EQ(maps[i].size(3), expected[i]) << i;
  }
}

TEST_P(EveryBackbone, LogitsOverTheBinsAndGradientsReachEveryParameter) {
  torch::manual_seed(1);
  nn::LineNetwork net(nn::LineNetworkOptions{GetParam(), 24, 32});
  net->train();
  const torch::Tensor y = net->forward(torch::randn({2, 3, 128, 160}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 1, 24, 32}));
  torch::nn::functional::binary_cross_entropy_with_logits(y, torch::rand({2, 1, 24, 32})).backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0) << p.key();
  }
}

TEST_P(EveryBackbone, FoldingBatchNormAndChannelsLastKeepTheOutput) {
  torch::manual_seed(2);
  nn::LineNetwork net(nn::LineNetworkOptions{GetParam(), 20, 24});
  net->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 2; ++i) net->forward(torch::randn({2, 3, 96, 96}) * 2 + 0.5);
  }
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 96, 96});
  const torch::Tensor before = net->forward(x);
  nn::FoldAllNorms(*net);
  nn::ToChannelsLast(*net);
  const torch::Tensor after = net->forward(x.contiguous(at::MemoryFormat::ChannelsLast));
  EXPECT_LT((before - after).abs().max().item<double>(), 1e-4 * (1 + before.abs().max().item<double>()));
}

TEST_P(EveryBackbone, BFloat16InferenceFollowsFloat32) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "no bfloat16 units on this route: bf16 runs fp32 (precision.hpp)";
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({1, 3, 96, 96});
  const std::function<nn::LineNetwork()> make = [&] { return nn::LineNetwork(nn::LineNetworkOptions{GetParam(), 20, 24}); };
  EXPECT_LT(test::BFloat16RelativeError(make, 96, x), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Lines, EveryBackbone, ::testing::ValuesIn(nn::LineBackbones()),
                         [](const auto& info) { return info.param; });

TEST(LineNetwork, ReferenceChannelCounts) {
  // MobileNetV2: FPN 32, DHT layers 32 -> 32, fusion 128 -> 1; ResNets: 256, 128, 512 -> 1.
  for (const auto& [backbone, fusion_in] : {std::pair<std::string, int64_t>{"mobilenetv2", 128}, {"resnet18", 512}}) {
    nn::LineNetwork net(nn::LineNetworkOptions{backbone, 100, 100});
    const auto params = net->named_parameters();
    EXPECT_EQ(params["fusion.weight"].sizes(), (std::vector<int64_t>{1, fusion_in, 1, 1})) << backbone;
  }
}

TEST(LineModelFile, RoundTripKeepsInfoAndOutputs) {
  const std::string dir = test::ScratchDir();
  LineModelInfo info;
  info.backbone = "mobilenetv2";
  info.numangle = 30;
  info.numrho = 40;
  info.input = {96, 64};
  info.line_kind = "row";
  info.input_kind = "overlay";
  torch::manual_seed(3);
  LineModel model = MakeLineModel(info);
  SaveLineModel(model, dir + "/m.agronav");
  LineModel back = LoadLineModel(dir + "/m.agronav");
  EXPECT_EQ(back.info.backbone, "mobilenetv2");
  EXPECT_EQ(back.info.numangle, 30);
  EXPECT_EQ(back.info.numrho, 40);
  EXPECT_EQ(back.info.input.width, 96);
  EXPECT_EQ(back.info.input.height, 64);
  EXPECT_EQ(back.info.line_kind, "row");
  EXPECT_EQ(back.info.input_kind, "overlay");
  EXPECT_EQ(back.info.parameters, model.info.parameters);
  // fp16 weights: outputs agree to half precision.
  model.network->eval();
  back.network->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 64, 96});
  const torch::Tensor a = model.network->forward(x), b = back.network->forward(x);
  EXPECT_LT((a - b).abs().max().item<double>(), 2e-2 * (1 + a.abs().max().item<double>()));

  // The detector reads the same file; its probability map has the bins' shape.
  const auto detector = LearnedLineDetector::Load(dir + "/m.agronav");
  const cv::Mat p = detector->Probability(cv::Mat(120, 200, CV_8UC3, cv::Scalar(30, 90, 60)));
  EXPECT_EQ(p.rows, 30);
  EXPECT_EQ(p.cols, 40);
  double lo = 0, hi = 0;
  cv::minMaxLoc(p, &lo, &hi);
  EXPECT_GE(lo, 0);
  EXPECT_LE(hi, 1);
  for (const ScoredLine& l : detector->Detect(cv::Mat(120, 200, CV_8UC3, cv::Scalar(30, 90, 60)))) {
    EXPECT_GE(std::min(l.line.p1.x, l.line.p2.x), 0);
    EXPECT_LE(std::max(l.line.p1.x, l.line.p2.x), 199);
    EXPECT_LE(std::max(l.line.p1.y, l.line.p2.y), 119);
  }
}

TEST(LineModelFile, BadFilesFailWithTheirProblem) {
  const std::string dir = test::ScratchDir();
  auto expect = [](const std::string& path, const std::string& problem) {
    test::ExpectInputError([](const std::string& p) { LoadLineModel(p); }, path, problem);
  };
  expect(dir + "/none.agronav", "no such model file");
  std::ofstream(dir + "/text.agronav") << "not a model";
  expect(dir + "/text.agronav", "not a readable model file");
  LineModelInfo info;
  info.backbone = "mobilenetv2";
  SaveLineModel(MakeLineModel(info), dir + "/good.agronav");
  std::filesystem::copy_file(dir + "/good.agronav", dir + "/cut.agronav");
  std::filesystem::resize_file(dir + "/cut.agronav", std::filesystem::file_size(dir + "/good.agronav") / 2);
  expect(dir + "/cut.agronav", "not a readable model file");
  torch::serialize::OutputArchive seg;
  seg.write("agronav_model", c10::IValue(std::string("segmentation")));
  seg.save_to(dir + "/seg.agronav");
  expect(dir + "/seg.agronav", "not a lines model");
  EXPECT_THROW(nn::MakeLineBackbone("vgg16"), ConfigError);
  info.line_kind = "curb";
  EXPECT_THROW(MakeLineModel(info), ConfigError);
}

}  // namespace
}  // namespace agronav

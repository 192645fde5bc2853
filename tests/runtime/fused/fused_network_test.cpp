// The fused network: shapes, end-to-end gradients, the inference form, and
// its model file.
#include "runtime/fused/nn/fused_network.hpp"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/precision.hpp"
#include "runtime/fused/fused_model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

nn::FusedNetworkOptions Small(int numangle = 20, int numrho = 24) {
  return nn::FusedNetworkOptions{"fused-mobilenetv3-small", 8, numangle, numrho};
}

TEST(FusedNetwork, SegmentationAtHalfAndOneHoughMapPerKind) {
  torch::manual_seed(1);
  nn::FusedNetwork net(Small());
  net->eval();
  torch::NoGradGuard no_grad;
  const nn::FusedOutputs out = net->forward(torch::randn({2, 3, 96, 128}));
  EXPECT_EQ(out.seg_logits.sizes(), (std::vector<int64_t>{2, 8, 48, 64}));
  EXPECT_EQ(out.hough_logits.sizes(), (std::vector<int64_t>{2, 2, 20, 24}));
  EXPECT_EQ(out.hough_logits.scalar_type(), torch::kFloat);
  EXPECT_EQ(nn::FusedLineKinds(), (std::vector<std::string>{"row", "boundary"}));
}

// The line loss alone must reach the segmentation head: the line head reads
// its class probabilities (the learned overlay), end to end.
TEST(FusedNetwork, TheLineLossTrainsTheSegmentationHeadToo) {
  torch::manual_seed(2);
  nn::FusedNetwork net(Small());
  net->train();
  const nn::FusedOutputs out = net->forward(torch::randn({2, 3, 64, 64}));
  torch::nn::functional::binary_cross_entropy_with_logits(out.hough_logits, torch::rand({2, 2, 20, 24})).backward();
  int head_with_gradient = 0, head = 0;
  for (const auto& p : net->named_parameters()) {
    if (p.key().rfind("decode_head.conv_seg.", 0) != 0) continue;  // the head's classifier
    ++head;
    if (p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0) ++head_with_gradient;
  }
  EXPECT_GT(head, 0);
  EXPECT_EQ(head_with_gradient, head);
  for (const auto& p : net->named_parameters()) {
    if (p.key().rfind("line_head.", 0) == 0) {
      EXPECT_TRUE(p.value().grad().defined()) << p.key();
    }
  }
}

TEST(FusedNetwork, OutputPriorSetsEachKindsBias) {
  nn::FusedNetwork net(Small());
  net->line_head()->SetOutputPrior({0.01, 0.2});
  net->eval();
  torch::NoGradGuard no_grad;
  // With zero input features the fusion's bias dominates: check it through the parameters.
  const torch::Tensor bias = net->line_head()->named_parameters()["fusion.bias"];
  EXPECT_NEAR(bias[0].item<double>(), std::log(0.01 / 0.99), 1e-6);
  EXPECT_NEAR(bias[1].item<double>(), std::log(0.2 / 0.8), 1e-6);
}

// Folding the norms, merging the head and NHWC keep both outputs. The
// reference is the eval-mode network through libtorch, whose NCHW float
// convolutions on aarch64 take other algorithms than x86's oneDNN (NNPACK
// is built in): 2.4e-3 and 3.0e-3 apart there, measured under qemu.
TEST(FusedNetwork, TheInferenceFormKeepsBothOutputs) {
  torch::manual_seed(3);
  nn::FusedNetwork net(Small());
  net->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) net->forward(torch::randn({2, 3, 72, 88}) * 2 + 0.5);  // BN statistics away from (0, 1)
  }
  net->eval();
  const torch::Tensor x = torch::randn({1, 3, 72, 88});
  nn::FusedOutputs before;
  {
    torch::NoGradGuard no_grad;
    before = net->forward(x);
  }
  nn::PrepareForInference(*net, true, true, Precision::kFloat32);
  torch::InferenceMode inference;
  const nn::FusedOutputs after = net->forward(x.contiguous(at::MemoryFormat::ChannelsLast));
  const auto relative = [](const torch::Tensor& a, const torch::Tensor& b) {
    return (a.to(torch::kFloat) - b.to(torch::kFloat)).norm().item<double>() / b.norm().item<double>();
  };
#if defined(__aarch64__)
  const double tolerance = 1e-2;
#else
  const double tolerance = 1e-4;
#endif
  EXPECT_LT(relative(after.seg_logits, before.seg_logits), tolerance);
  EXPECT_LT(relative(after.hough_logits, before.hough_logits), tolerance);
}

// Output stride 16 halves the deepest map: the same outputs' sizes, the same
// weights as stride 8 (so that one can start from the other), not Large's.
TEST(FusedNetwork, OutputStride16KeepsTheOutputsAndTheWeights) {
  torch::manual_seed(6);
  nn::FusedNetwork net(nn::FusedNetworkOptions{"fused-mobilenetv3-small-os16", 8, 20, 24});
  net->eval();
  torch::NoGradGuard no_grad;
  const nn::FusedOutputs out = net->forward(torch::randn({1, 3, 96, 128}));
  EXPECT_EQ(out.seg_logits.sizes(), (std::vector<int64_t>{1, 8, 48, 64}));
  EXPECT_EQ(out.hough_logits.sizes(), (std::vector<int64_t>{1, 2, 20, 24}));
  nn::FusedNetwork stride8(Small());
  nn::CopyWeights(*net, *stride8);  // asserts the same parameters
  EXPECT_EQ(net->parameters().size(), stride8->parameters().size());
  EXPECT_TRUE(nn::SameFusedWeights("fused-mobilenetv3-small", "fused-mobilenetv3-small-os16"));
  EXPECT_FALSE(nn::SameFusedWeights("fused-mobilenetv3-small", "fused-mobilenetv3-large"));
}

TEST(FusedNetwork, UnknownArchitectureNamesTheKnownOnes) {
  try {
    nn::FusedNetwork net(nn::FusedNetworkOptions{"fused-resnet", 8, 20, 24});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fused-mobilenetv3-small"));
  }
}

TEST(FusedModelFile, RoundTripGivesTheSameAnalysis) {
  const std::string dir = test::ScratchDir();
  FusedModelInfo info;
  info.numangle = 20;
  info.numrho = 24;
  info.input = {96, 64};
  info.default_line_kind = "boundary";
  torch::manual_seed(4);
  FusedModelFile model = MakeFusedModel(info);
  model.network->line_head()->SetOutputPrior({0.3, 0.3});
  SaveFusedModel(model, dir + "/m.agronav");
  const auto loaded = FusedModel::Load(dir + "/m.agronav");
  EXPECT_EQ(loaded->info().input.width, 96);
  EXPECT_EQ(loaded->info().default_line_kind, "boundary");
  EXPECT_EQ(loaded->info().parameters, model.info.parameters);

  cv::Mat frame(90, 160, CV_8UC3);
  cv::randu(frame, 0, 255);
  const FusedAnalysis a = loaded->Analyse(frame);
  ASSERT_EQ(a.labels.size(), frame.size());
  ASSERT_EQ(a.hough.size(), 2u);
  EXPECT_EQ(a.hough[0].rows, 20);
  EXPECT_EQ(a.hough[0].cols, 24);
  double lo, hi;
  cv::minMaxLoc(a.hough[1], &lo, &hi);
  EXPECT_GT(lo, 0);
  EXPECT_LT(hi, 1);
  // Lines come back in the frame's pixels, border to border.
  for (const ScoredLine& l : loaded->Lines(a, "row")) {
    for (const Point& p : {l.line.p1, l.line.p2}) {
      EXPECT_GE(p.x, -1e-6);
      EXPECT_LE(p.x, 159 + 1e-6);
      EXPECT_GE(p.y, -1e-6);
      EXPECT_LE(p.y, 89 + 1e-6);
    }
  }
  EXPECT_THROW(loaded->Lines(a, "semantic"), ConfigError);
  FusedModelOptions int8;
  int8.precision = Precision::kInt8;
  try {
    FusedModel::Load(dir + "/m.agronav", int8);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no int8 calibration"));
  }
}

// bf16 (where the route has bfloat16 units) keeps the fused outputs close
// to fp32: labels agree almost everywhere, Hough maps within a few percent.
TEST(FusedModelFile, BFloat16FollowsFloat32) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "bf16 is emulated on this route (no bfloat16 units): nothing to compare";
  const std::string dir = test::ScratchDir();
  FusedModelInfo info;
  info.numangle = 20;
  info.numrho = 24;
  info.input = {96, 64};
  torch::manual_seed(5);
  FusedModelFile model = MakeFusedModel(info);
  SaveFusedModel(model, dir + "/m.agronav");
  FusedModelOptions bf16;
  bf16.precision = Precision::kBFloat16;
  const auto a = FusedModel::Load(dir + "/m.agronav"), b = FusedModel::Load(dir + "/m.agronav", bf16);
  cv::Mat frame(90, 160, CV_8UC3);
  cv::randu(frame, 0, 255);
  const FusedAnalysis fa = a->Analyse(frame), fb = b->Analyse(frame);
  EXPECT_GT(cv::countNonZero(fa.labels == fb.labels), 0.9 * frame.total());
  for (size_t k = 0; k < fa.hough.size(); ++k)
    EXPECT_LT(cv::norm(fa.hough[k], fb.hough[k], cv::NORM_L2) / cv::norm(fa.hough[k], cv::NORM_L2), 0.05) << k;
}

TEST(FusedModelFile, BadFilesNameTheFileAndTheProblem) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/junk.agronav") << "not a model";
  test::ExpectInputError([](const std::string& p) { LoadFusedModel(p); }, dir + "/junk.agronav", "");
  test::ExpectInputError([](const std::string& p) { LoadFusedModel(p); }, dir + "/missing.agronav", "");
  FusedModelInfo info;
  info.input = {100, 64};
  EXPECT_THROW(MakeFusedModel(info), ConfigError);  // sides must be multiples of 8
}

}  // namespace
}  // namespace agronav

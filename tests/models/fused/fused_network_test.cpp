// The fused network: shapes, end-to-end gradients, the inference form, and
// its model file.
#include "models/fused/nn/fused_network.hpp"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/precision.hpp"
#include "nn/kernels/argmax_of_resized.hpp"
#include "nn/kernels/guided_filter.hpp"
#include "nn/layers.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/lines/line_model_file.hpp"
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
class FusedInferenceForm : public ::testing::TestWithParam<std::string> {};

TEST_P(FusedInferenceForm, KeepsBothOutputs) {
  torch::manual_seed(3);
  nn::FusedNetwork net(nn::FusedNetworkOptions{GetParam(), 8, 20, 24});
  net->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) net->forward(torch::randn({2, 3, 72, 88}) * 2 + 0.5);  // BN statistics away from (0, 1)
    for (const auto& p : net->named_parameters())  // context blocks that are not the identity
      if (p.key().find("pointwise.bn.weight") != std::string::npos) p.value().uniform_(0.5, 1.5);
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

INSTANTIATE_TEST_SUITE_P(Architectures, FusedInferenceForm,
                         ::testing::Values("fused-mobilenetv3-small", "fused-mobilenetv3-small-os16-hough-context"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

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
  EXPECT_TRUE(nn::CanStartFrom("fused-mobilenetv3-small", "fused-mobilenetv3-small-os16"));
  EXPECT_TRUE(nn::CanStartFrom("fused-mobilenetv3-small-os16", "fused-mobilenetv3-small"));
  EXPECT_FALSE(nn::CanStartFrom("fused-mobilenetv3-small", "fused-mobilenetv3-large"));
}

// The Hough context blocks start as the identity: the network with them,
// given the weights of one without, has its outputs; once their scales move,
// it does not, and the line loss reaches every one of their parameters.
TEST(FusedNetwork, HoughContextStartsAsTheNetworkWithout) {
  torch::manual_seed(7);
  nn::FusedNetwork plain(nn::FusedNetworkOptions{"fused-mobilenetv3-small-os16", 8, 20, 24});
  nn::FusedNetwork context(nn::FusedNetworkOptions{"fused-mobilenetv3-small-os16-hough-context", 8, 20, 24});
  EXPECT_TRUE(nn::CanStartFrom("fused-mobilenetv3-small-os16-hough-context", "fused-mobilenetv3-small"));
  EXPECT_FALSE(nn::CanStartFrom("fused-mobilenetv3-small-os16", "fused-mobilenetv3-small-os16-hough-context"));
  EXPECT_THROW(nn::CopyWeightsInto(*context, *plain), std::invalid_argument);
  nn::CopyWeightsInto(*plain, *context);
  plain->eval();
  context->eval();
  const torch::Tensor x = torch::randn({1, 3, 64, 96});
  {
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::equal(context->forward(x).hough_logits, plain->forward(x).hough_logits));
    for (const auto& p : context->line_head()->named_parameters())
      if (p.key().find("pointwise.bn.weight") != std::string::npos) p.value().fill_(0.5);
    EXPECT_FALSE(torch::allclose(context->forward(x).hough_logits, plain->forward(x).hough_logits, 1e-3, 1e-3));
  }
  context->train();
  const nn::FusedOutputs out = context->forward(torch::randn({2, 3, 64, 64}));
  torch::nn::functional::binary_cross_entropy_with_logits(out.hough_logits, torch::rand({2, 2, 20, 24})).backward();
  int blocks = 0;
  for (const auto& p : context->line_head()->named_parameters()) {
    if (p.key().rfind("context", 0) != 0) continue;
    ++blocks;
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0) << p.key();
  }
  EXPECT_EQ(blocks, 2 * 2 * 3);  // 2 blocks, 2 layers, conv weight and norm weight and shift
}

TEST(FusedNetwork, UnknownArchitectureNamesTheKnownOnes) {
  try {
    nn::FusedNetwork net(nn::FusedNetworkOptions{"fused-resnet", 8, 20, 24});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fused-mobilenetv3-small"));
  }
}

// A model small enough to run in a test: 20 x 24 bins, 96x64 input.
FusedModelInfo SmallModelInfo() {
  FusedModelInfo info;
  info.numangle = 20;
  info.numrho = 24;
  info.input = {96, 64};
  return info;
}

// A 160x90 frame of uniform noise.
cv::Mat NoiseFrame() {
  cv::Mat frame(90, 160, CV_8UC3);
  cv::randu(frame, 0, 255);
  return frame;
}

TEST(FusedModelFile, RoundTripGivesTheSameAnalysis) {
  const std::string dir = test::ScratchDir();
  FusedModelInfo info = SmallModelInfo();
  info.default_line_kind = "boundary";
  torch::manual_seed(4);
  FusedModelFile model = MakeFusedModel(info);
  model.network->line_head()->SetOutputPrior({0.3, 0.3});
  SaveFusedModel(model, dir + "/m.agronav");
  const auto loaded = FusedModel::Load(dir + "/m.agronav");
  EXPECT_EQ(loaded->info().input.width, 96);
  EXPECT_EQ(loaded->info().default_line_kind, "boundary");
  EXPECT_EQ(loaded->info().parameters, model.info.parameters);

  const cv::Mat frame = NoiseFrame();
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

// The labels: with mask_refinement off, the class of the largest resized
// logit; on, the same steps written out here, class by class (the model
// takes differences from one class and evaluates them in one pass; the
// guided filter's fits are held to the algorithm by
// tests/nn/kernels/guided_filter_test.cpp): the probabilities of the
// classes present, the vegetation's weighted, resized to the input, fitted
// with the input frame as guide, the fits resized to the frame and evaluated
// with its colours, then the argmax.
TEST(FusedModelFile, RefinedLabelsAreTheArgmaxOfTheGuidedFilteredProbabilities) {
  const std::string dir = test::ScratchDir();
  FusedModelInfo info = SmallModelInfo();
  torch::manual_seed(6);
  FusedModelFile model = MakeFusedModel(info);
  cv::Mat frame = NoiseFrame();
  cv::GaussianBlur(frame, frame, cv::Size(9, 9), 3);  // regions, not noise: the filter has edges to follow
  const cv::Mat input = ResizeForLines(frame, info.input);
  {
    // Classes 1 and 2 alone present, about as likely as each other: the
    // labels must map the present classes' indices back to theirs.
    torch::NoGradGuard no_grad;
    model.network->eval();
    const torch::Tensor logits = model.network->forward(LineBatch({input}, false)).seg_logits;
    const float tie = (logits[0][1] - logits[0][2]).median().item<float>();
    torch::Tensor bias = model.network->named_parameters()["decode_head.conv_seg.bias"];
    bias[2] += tie;
    for (int64_t k : {0, 3, 4, 5, 6, 7}) bias[k] -= 30;
  }
  SaveFusedModel(model, dir + "/m.agronav");

  FusedModelFile reference = LoadFusedModel(dir + "/m.agronav");
  reference.network->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = reference.network->forward(LineBatch({input}, false)).seg_logits.contiguous();
  const torch::Tensor coarse = torch::softmax(logits, 1);
  const torch::Tensor peak = coarse[0].amax({1, 2});
  std::vector<int64_t> present;
  for (int64_t k = 0; k < coarse.size(1); ++k)
    if (peak[k].item<float>() >= 0.5f / static_cast<float>(coarse.size(1))) present.push_back(k);
  ASSERT_EQ(present, (std::vector<int64_t>{1, 2}));
  const double vegetation_weight = MaskRefinement{}.vegetation_weight;
  ASSERT_NE(vegetation_weight, 1.0);  // so that the weight is seen
  const torch::Tensor probability =
      nn::Resize(coarse.index_select(1, torch::tensor(present)), {info.input.height, info.input.width}).contiguous();
  std::vector<torch::Tensor> scores;  // each present class's filtered score at the frame's pixels
  {
    const nn::GuidedFilter filter(input, 4, 1e-4);  // gone before the model's own (one at a time on a thread)
    const torch::Tensor c = torch::from_blob(frame.data, {frame.rows, frame.cols, 3}, torch::kUInt8)
                                .to(torch::kFloat).permute({2, 0, 1}) / 255;
    for (size_t k = 0; k < present.size(); ++k) {
      const double weight = present[k] == adaptation::kVegetation ? vegetation_weight : 1.0;
      const torch::Tensor weighted = (probability[0][static_cast<int64_t>(k)] * weight).contiguous();
      torch::Tensor means = torch::empty({1, 4, info.input.height, info.input.width});
      filter.FitMeans(cv::Mat(input.rows, input.cols, CV_32F, weighted.data_ptr<float>()), means.data_ptr<float>());
      const torch::Tensor at_frame = nn::Resize(means, {frame.rows, frame.cols})[0];
      scores.push_back((at_frame.slice(0, 0, 3) * c).sum(0) + at_frame[3]);
    }
  }
  const torch::Tensor expected_index = torch::stack(scores).argmax(0);
  const torch::Tensor plain = nn::ArgmaxOfResized(logits, {{info.input.height, info.input.width}, {frame.rows, frame.cols}})[0];

  const FusedAnalysis refined = FusedModel::Load(dir + "/m.agronav")->Analyse(frame);
  FusedModelOptions off;
  off.mask_refinement = std::nullopt;
  const FusedAnalysis unrefined = FusedModel::Load(dir + "/m.agronav", off)->Analyse(frame);
  int differ = 0, refined_differ = 0;
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x) {
      const auto index = expected_index[y][x].item<int64_t>();
      refined_differ += refined.labels.at<std::uint8_t>(y, x) != present[index];
      differ += unrefined.labels.at<std::uint8_t>(y, x) != plain[y][x].item<std::uint8_t>();
    }
  // The inference form (folded batch norm, channels-last) rounds otherwise:
  // a few labels at near-ties may differ.
  EXPECT_LT(refined_differ, frame.total() / 200);
  EXPECT_LT(differ, frame.total() / 200);
  // And the refinement changes labels (else this test would not see it).
  EXPECT_GT(cv::countNonZero(refined.labels != unrefined.labels), 0);
}

// bf16 (where the route has bfloat16 units) keeps the fused outputs close
// to fp32: labels agree almost everywhere, Hough maps within a few percent.
TEST(FusedModelFile, BFloat16FollowsFloat32) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "bf16 is emulated on this route (no bfloat16 units): nothing to compare";
  const std::string dir = test::ScratchDir();
  FusedModelInfo info = SmallModelInfo();
  torch::manual_seed(5);
  FusedModelFile model = MakeFusedModel(info);
  SaveFusedModel(model, dir + "/m.agronav");
  FusedModelOptions bf16;
  bf16.precision = Precision::kBFloat16;
  const auto a = FusedModel::Load(dir + "/m.agronav"), b = FusedModel::Load(dir + "/m.agronav", bf16);
  const cv::Mat frame = NoiseFrame();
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

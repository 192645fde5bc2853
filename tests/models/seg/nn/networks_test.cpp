// The segmentation networks: shapes, gradients, the inference form, model files.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/precision.hpp"

#include "agronav/error.hpp"
#include "agronav/segmenter.hpp"
#include "nn/layers.hpp"
#include "nn_test_support.hpp"
#include "models/seg/model_file.hpp"
#include "models/seg/nn/networks.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

class EveryArchitecture : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryArchitecture, LogitsAtInputSizeAndGradientsReachEveryParameter) {
  torch::manual_seed(1);
  auto net = nn::MakeSegNetwork(GetParam(), 5);
  net->train();
  // Sizes that are not multiples of the stride, and smaller than the
  // reference's 49x49 pooling window at 1/8.
  for (const auto& [h, w] : {std::pair<int64_t, int64_t>{64, 96}, {90, 70}}) {
    const torch::Tensor x = torch::randn({2, 3, h, w});
    const torch::Tensor y = net->forward(x);
    EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 5, h, w}));
  }
  net->zero_grad();
  // The training loss reaches auxiliary heads too (ResNeSt's, weight 0.4).
  nn::SegTrainingLoss(*net, torch::randn({2, 3, 64, 64}), torch::randint(0, 5, {2, 64, 64}, torch::kLong)).backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0) << p.key();
  }
}

TEST_P(EveryArchitecture, InferenceFormKeepsTheOutput) {
  torch::manual_seed(2);
  auto net = nn::MakeSegNetwork(GetParam(), 4);
  // Running statistics away from (0, 1), so that folding has work to do.
  net->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) net->forward(torch::randn({2, 3, 64, 64}) * 2 + 0.5);
  }
  net->eval();
  torch::NoGradGuard no_grad;
  // 72x88 halves evenly down to 1/8; 70x90 does not (35x45, 18x23, 9x12), so
  // the LR-ASPP head's merged steps resize by other factors than 2.
  const std::vector<torch::Tensor> inputs = {torch::randn({1, 3, 72, 88}), torch::randn({1, 3, 70, 90})};
  std::vector<torch::Tensor> before;
  for (const torch::Tensor& x : inputs) before.push_back(net->forward(x));
  // Norms folded, and the convolutions that folding leaves linear merged.
  nn::PrepareForInference(*net, true, false);
  for (size_t i = 0; i < inputs.size(); ++i) {
    const torch::Tensor after = net->forward(inputs[i]);
    EXPECT_EQ(after.scalar_type(), torch::kFloat);
    // Float32 re-association only: relative to the logits' scale.
    EXPECT_LT((before[i] - after).abs().max().item<double>(), 1e-4 * (1 + before[i].abs().max().item<double>()))
        << inputs[i].sizes();
  }
}

TEST_P(EveryArchitecture, BFloat16InferenceFollowsFloat32) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "no bfloat16 units on this route: bf16 runs fp32 (precision.hpp)";
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({1, 3, 72, 88});
  const std::function<std::shared_ptr<nn::SegNetwork>()> make = [&] { return nn::MakeSegNetwork(GetParam(), 4); };
  // bfloat16 keeps 8 bits of mantissa: a few per cent after dozens of layers.
  EXPECT_LT(test::BFloat16RelativeError(make, 64, x), 0.05);
}

TEST(ResNeSt50FCN, AuxiliaryHeadOnStage3TrainsWithWeight04) {
  torch::manual_seed(4);
  auto net = nn::MakeSegNetwork("resnest50-fcn", 3);
  net->eval();  // no dropout: the two paths must agree exactly
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 48, 48});
  const auto out = net->ForwardForTraining(x);
  ASSERT_TRUE(out.auxiliary.defined());
  EXPECT_EQ(out.auxiliary.sizes(), (std::vector<int64_t>{1, 3, 48, 48}));
  EXPECT_TRUE(torch::allclose(out.logits, net->forward(x)));
  EXPECT_DOUBLE_EQ(net->AuxiliaryLossWeight(), 0.4);
  const torch::Tensor labels = torch::randint(0, 3, {1, 48, 48}, torch::kLong);
  const double expected = torch::nn::functional::cross_entropy(out.logits, labels).item<double>() +
                          0.4 * torch::nn::functional::cross_entropy(out.auxiliary, labels).item<double>();
  EXPECT_NEAR(nn::SegTrainingLoss(*net, x, labels).item<double>(), expected, 1e-5);
  EXPECT_FALSE(nn::MakeSegNetwork("mobilenetv3-small-lraspp", 3)->ForwardForTraining(x).auxiliary.defined());
}

INSTANTIATE_TEST_SUITE_P(Seg, EveryArchitecture, ::testing::ValuesIn(nn::SegArchitectures()),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name) if (c == '-') c = '_';
                           return name;
                         });

TEST(SegModelFile, RoundTripsAndSegments) {
  const std::string dir = test::ScratchDir();
  torch::manual_seed(3);
  SegModel model = NewSegModel("mobilenetv3-small-lraspp", ClassSet::kAdaptation, 8);
  model.network->eval();
  SaveSegModel(model, dir + "/m.agronav");
  EXPECT_FALSE(std::filesystem::exists(dir + "/m.agronav.partial"));
  // Weights are stored as fp16: a few MB for this network.
  EXPECT_LT(std::filesystem::file_size(dir + "/m.agronav"), 3u * 1024 * 1024);

  const SegModel loaded = LoadSegModel(dir + "/m.agronav");
  EXPECT_EQ(loaded.info.architecture, "mobilenetv3-small-lraspp");
  EXPECT_EQ(loaded.info.classes, ClassSet::kAdaptation);
  loaded.network->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 64, 64});
  const torch::Tensor a = model.network->forward(x), b = loaded.network->forward(x);
  // fp16 storage: weights rounded to 11 bits.
  EXPECT_LT((a - b).abs().max().item<double>(), 0.05 * (1 + a.abs().max().item<double>()));

  const auto segmenter = LearnedSegmenter::Load(dir + "/m.agronav");
  const cv::Mat labels = segmenter->Segment(cv::Mat(90, 160, CV_8UC3, cv::Scalar(30, 120, 60)));
  EXPECT_EQ(labels.size(), cv::Size(160, 90));
  EXPECT_EQ(labels.type(), CV_8UC1);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  EXPECT_LT(max_label, 8);
}

// SegmentWith's labels come from one pass over the coarse logits
// (ArgmaxOfResized); with `confidence` it resizes the logits themselves, for
// their softmax. Both give the same labels, through the segmenter's two
// resizes (to the input's size, then to the frame's), in both precisions.
TEST(SegmentWith, OnePassLabelsAreTheResizedLogitsArgmax) {
  torch::manual_seed(5);
  std::vector<Precision> precisions{Precision::kFloat32};
  if (CpuHasBFloat16()) precisions.push_back(Precision::kBFloat16);  // else bf16 runs fp32 (precision.hpp)
  for (Precision precision : precisions) {
    auto net = nn::MakeSegNetwork("mobilenetv3-small-lraspp", 8);
    net->train();
    {
      torch::NoGradGuard no_grad;  // BatchNorm statistics away from (0, 1): labels that vary
      for (int i = 0; i < 3; ++i) net->forward(torch::randn({2, 3, 64, 64}) * 2 + 0.5);
    }
    nn::PrepareForInference(*net, true, true, precision);
    cv::Mat frame(120, 200, CV_8UC3);
    cv::randu(frame, 0, 255);
    cv::Mat confidence;
    const cv::Mat fast = SegmentWith(*net, frame, 96, true);
    const cv::Mat reference = SegmentWith(*net, frame, 96, true, &confidence);
    ASSERT_EQ(fast.size(), frame.size());
    double max_label = 0;
    cv::minMaxLoc(reference, nullptr, &max_label);
    EXPECT_GT(max_label, 0) << "a constant map would make the comparison empty";
    EXPECT_LE(cv::countNonZero(fast != reference), frame.total() / 1000);
  }
}

TEST(SegModelFile, BadFilesFailWithTheirProblem) {
  const std::string dir = test::ScratchDir();
  auto expect = [](const std::string& path, const std::string& problem) {
    test::ExpectInputError([](const std::string& p) { LoadSegModel(p); }, path, problem);
  };
  expect(dir + "/none.agronav", "no such model file");
  std::ofstream(dir + "/text.agronav") << "not a model";
  expect(dir + "/text.agronav", "not a readable model file");

  SegModel model = NewSegModel("mobilenetv3-small-lraspp", ClassSet::kAgroscapes, 9);
  SaveSegModel(model, dir + "/good.agronav");
  const auto size = std::filesystem::file_size(dir + "/good.agronav");
  std::filesystem::copy_file(dir + "/good.agronav", dir + "/cut.agronav");
  std::filesystem::resize_file(dir + "/cut.agronav", size / 2);
  expect(dir + "/cut.agronav", "not a readable model file");

  // An archive of another kind (a torch module saved without our metadata).
  torch::serialize::OutputArchive other;
  other.write("weights/x", torch::zeros({2}));
  other.save_to(dir + "/other.agronav");
  expect(dir + "/other.agronav", "not an agronav segmentation model");
  EXPECT_THROW(nn::MakeSegNetwork("resnet-9000", 8), ConfigError);
}

// The int8 calibration travels in the model file; a model without it, or a
// network without int8 layers, cannot run in int8.
TEST(SegModelFile, KeepsTheInt8Calibration) {
  const std::string dir = test::ScratchDir();
  SegModel model = NewSegModel("mobilenetv3-small-lraspp", ClassSet::kAdaptation, 8);
  SaveSegModel(model, dir + "/plain.agronav");
  cv::Mat frame(96, 160, CV_8UC3);
  cv::theRNG().state = 5;
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  EXPECT_GT(QuantizeSegModel(dir + "/plain.agronav", {frame}, 160, dir + "/int8.agronav"), 30);
  const auto ranges = nn::Int8Ranges(*LoadSegModel(dir + "/int8.agronav").network);
  ASSERT_FALSE(ranges.empty());
  for (const auto& [path, r] : ranges) EXPECT_GT(r.output, 0) << path;
  // Prepared for int8, the calibrated layers run on int8 maps only where the
  // route has int8 dot products (precision.hpp).
  SegModel prepared = LoadSegModel(dir + "/int8.agronav");
  nn::PrepareForInference(*prepared.network, true, true, Precision::kInt8);
  int int8_enabled = 0;
  prepared.network->apply([&](torch::nn::Module& m) {
    if (auto* conv = m.as<nn::ConvNormActImpl>(); conv && conv->int8_enabled()) ++int8_enabled;
  });
  EXPECT_EQ(int8_enabled, CpuHasInt8DotProducts() ? static_cast<int>(ranges.size()) : 0);
  EXPECT_EQ(LoadSegModel(dir + "/plain.agronav").info.int8_layers, 0);
  EXPECT_EQ(LoadSegModel(dir + "/int8.agronav").info.int8_layers, static_cast<int>(ranges.size()));

  SegmenterOptions int8;
  int8.precision = Precision::kInt8;
  int8.input_width = 160;
  const cv::Mat labels = LearnedSegmenter::Load(dir + "/int8.agronav", int8)->Segment(frame);
  EXPECT_EQ(labels.size(), frame.size());
  test::ExpectInputError([&](const std::string& p) { LearnedSegmenter::Load(p, int8); }, dir + "/plain.agronav",
                         "no int8 calibration");
  SaveSegModel(NewSegModel("hrnetv2-w18-fcn", ClassSet::kAdaptation, 8), dir + "/hrnet.agronav");
  test::ExpectInputError([&](const std::string& p) { QuantizeSegModel(p, {frame}, 160, dir + "/x.agronav"); },
                         dir + "/hrnet.agronav", "no int8 layers");
}

}  // namespace
}  // namespace agronav

// The segmentation networks' building blocks.
#include "nn/layers.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

// The squeeze-and-excitation scale folded into the next 1x1 convolution's
// weights at inference (one image) equals scaling the map first; batches
// and training take the plain path.
TEST(ConvNormAct, ScaledInputFoldsIntoTheWeights) {
  torch::manual_seed(11);
  nn::ConvNormAct conv(nn::ConvNormActOptions{24, 16, 1, 1, 1, 1, true, false, nn::Activation::kHardSwish});
  conv->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) conv->forward(torch::randn({4, 24, 9, 9}) + 1);
  }
  conv->eval();
  nn::FoldAllNorms(*conv);
  torch::NoGradGuard no_grad;
  for (const int64_t batch : {1, 2}) {
    const torch::Tensor x = torch::randn({batch, 24, 13, 17}).contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor scale = torch::rand({batch, 24, 1, 1});
    const torch::Tensor expected = conv->forward(x * scale);
    const torch::Tensor got = conv->ForwardScaledPlus(x, scale, {});
    EXPECT_LT((got - expected).abs().max().item<double>(), 1e-5 * (1 + expected.abs().max().item<double>())) << batch;
    EXPECT_GT(expected.abs().max().item<double>(), 0.1);
  }
}

// Calibration: each range is the mean over the frames of each frame's
// largest magnitude (hand-computed); layers not int8-capable record nothing,
// and nothing is recorded without a recorder.
TEST(CalibrationRecorder, RangesAreTheMeanOfEachFramesLargestMagnitude) {
  torch::NoGradGuard no_grad;
  nn::ConvNormAct conv(nn::ConvNormActOptions{2, 2, 1, 1, 1, 1, false, false, nn::Activation::kNone, true});
  nn::ConvNormAct plain(nn::ConvNormActOptions{2, 2, 1, 1, 1, 1, false, false, nn::Activation::kNone, false});
  for (auto* c : {&conv, &plain}) (*c)->weight().copy_(torch::tensor({2.0f, 0.0f, 0.0f, 1.0f}).view({2, 2, 1, 1}));
  const torch::Tensor first = torch::tensor({1.0f, -3.0f}).view({1, 2, 1, 1});   // output (2, -3): 3
  const torch::Tensor second = torch::tensor({-2.5f, 5.0f}).view({1, 2, 1, 1});  // output (-5, 5): 5
  conv->forward(first);  // before any recorder
  {
    const nn::CalibrationRecorder recording;
    for (const torch::Tensor& x : {first, second}) {
      conv->forward(x);
      plain->forward(x);
    }
  }
  conv->forward(second * 10);  // after it
  EXPECT_FLOAT_EQ(conv->ranges().input, 4.0f);   // (3 + 5) / 2
  EXPECT_FLOAT_EQ(conv->ranges().output, 4.0f);  // (3 + 5) / 2
  EXPECT_EQ(plain->ranges().output, 0.0f);
  EXPECT_FALSE(nn::CalibrationActive());
}

}  // namespace
}  // namespace agronav

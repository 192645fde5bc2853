// The segmentation networks' building blocks.
#include "../../src/seg/nn/layers.hpp"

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

}  // namespace
}  // namespace agronav

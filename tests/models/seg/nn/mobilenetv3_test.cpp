// The encoder's output strides: at 16 it must compute the stride-8
// encoder's features at every other pixel, with the same weights (what lets
// a stride-16 model start from a stride-8 one).
#include "models/seg/nn/mobilenetv3.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "nn/layers.hpp"

namespace agronav {
namespace {

// Weights that keep the activations' scale through the depth (the
// reference initialization shrinks them to 1e-7 here, where a wrong tap would
// hide), and squeeze-excite scales of exactly 1: their means differ between
// the two grids, so the equality holds only with constant scales.
void TestWeights(nn::MobileNetV3Impl& net) {
  torch::NoGradGuard no_grad;
  for (auto& p : net.named_parameters()) {
    torch::Tensor w = p.value();
    if (p.key().find(".se.") != std::string::npos) {
      if (w.dim() == 4) w.zero_();
      else w.fill_(10.0);  // ReLU(10), then hard sigmoid(10) = 1
    } else if (w.dim() == 4) {
      w.normal_(0, std::sqrt(2.0 / static_cast<double>(w[0].numel())));
    }
  }
}

TEST(MobileNetV3, OutputStride16IsStride8AtEveryOtherPixel) {
  for (const nn::MobileNetV3Size size : {nn::MobileNetV3Size::kSmall, nn::MobileNetV3Size::kLarge}) {
    torch::manual_seed(3);
    nn::MobileNetV3 dense(size, 8), strided(size, 16);
    TestWeights(*dense);
    nn::CopyWeights(*dense, *strided);
    dense->eval();
    strided->eval();
    torch::NoGradGuard no_grad;
    const torch::Tensor x = torch::randn({1, 3, 96, 128});
    const std::vector<torch::Tensor> a = dense->forward(x), b = strided->forward(x);
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(b.size(), 3u);
    EXPECT_EQ(a[2].sizes(), (std::vector<int64_t>{1, a[2].size(1), 12, 16}));
    EXPECT_EQ(b[2].sizes(), (std::vector<int64_t>{1, a[2].size(1), 6, 8}));
    for (int level = 0; level < 2; ++level) EXPECT_TRUE(torch::equal(a[level], b[level])) << "level " << level;
    const torch::Tensor every_other = a[2].index({torch::indexing::Slice(), torch::indexing::Slice(),
                                                  torch::indexing::Slice(0, torch::indexing::None, 2),
                                                  torch::indexing::Slice(0, torch::indexing::None, 2)});
    const double scale = every_other.abs().max().item<double>();
    ASSERT_GT(scale, 0);
    EXPECT_LT((b[2] - every_other).abs().max().item<double>(), 1e-4 * scale);
  }
}

}  // namespace
}  // namespace agronav

// The int8 kernels' weights: integers per output channel, with the squeeze
// and excitation scale of the input folded in.
#include "nn/kernels/int8_weights.hpp"

#include <gtest/gtest.h>

#include "nn_test_support.hpp"

namespace agronav {
namespace {

class Int8WeightsLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, Int8WeightsLoop, test::EveryKernelRoute(), test::KernelRouteName);

// The tensor formula, written out here.
torch::Tensor Expected(const torch::Tensor& weight, const torch::Tensor& input_scale, const torch::Tensor& scales) {
  const torch::Tensor w = weight.to(torch::kFloat) * input_scale.view({1, -1, 1, 1});
  return (w / scales.view({-1, 1, 1, 1})).round().clamp(-127, 127).to(torch::kChar);
}

TEST(Int8Weights, ScalesAreTheLargestWeightOver127) {
  const torch::Tensor w = torch::tensor({1.27f, -2.54f, 0.5f, 0.0f, 0.0f, 0.0f}).view({2, 3, 1, 1});
  const torch::Tensor scales = nn::Int8WeightScales(w);
  ASSERT_EQ(scales.numel(), 2);
  EXPECT_FLOAT_EQ(scales[0].item<float>(), 0.02f);
  EXPECT_GT(scales[1].item<float>(), 0.0f);  // an all-zero channel still divides
}

// By hand: ties to even, and saturation at +-127 (never -128).
TEST_P(Int8WeightsLoop, HandComputed) {
  const torch::Tensor w = torch::tensor({0.25f, 1.25f, 100.0f, -0.75f, -3.0f, -300.0f}).view({2, 3, 1, 1});
  const torch::Tensor s = torch::tensor({1.0f, 0.5f, 2.0f});
  const torch::Tensor q = nn::Int8Weights(w, s, torch::tensor({0.5f, 1.0f}), GetParam());
  // 0.5 -> 0, 1.25 -> 1, 400 -> 127; -0.75 -> -1, -1.5 -> -2, -600 -> -127
  EXPECT_TRUE(q.flatten().equal(torch::tensor({0, 1, 127, -1, -2, -127}, torch::kChar)));
}

// Exactly the formula's integers for float32 and bfloat16 weights, widths
// with a partial last step of 16, 1x1 (the one-pass loop) and 3x3.
TEST_P(Int8WeightsLoop, EqualTheTensorFormula) {
  torch::manual_seed(5);
  for (const torch::ScalarType type : {torch::kFloat, torch::kBFloat16})
    for (const int64_t k : {1, 3}) {
      const torch::Tensor w = torch::randn({37, 45, k, k}).to(type);
      const torch::Tensor s = torch::rand({45}) + 0.01f;
      const torch::Tensor scales = nn::Int8WeightScales(w) * 0.5f;  // some saturate
      const torch::Tensor q = nn::Int8Weights(w, s, scales, GetParam());
      EXPECT_TRUE(q.equal(Expected(w, s, scales))) << "type " << type << ", " << k << "x" << k;
    }
}

}  // namespace
}  // namespace agronav

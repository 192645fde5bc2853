// The NHWC depthwise loop against libtorch's convolution (the reference).
#include "nn/kernels/depthwise_nhwc.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "nn_test_support.hpp"

namespace agronav::nn {
namespace {

class EveryLoop : public test::KernelRouteTest {};

TEST_P(EveryLoop, EqualsTorchConvolutionOverShapesStridesAndDilations) {
  torch::manual_seed(11);
  torch::NoGradGuard no_grad;
  struct Case { int64_t n, c, h, w, k, stride, dilation; bool bias; };
  for (const Case& t : {Case{1, 8, 13, 17, 3, 1, 1, true}, Case{2, 24, 20, 15, 3, 1, 2, false}, Case{1, 40, 11, 9, 5, 1, 4, true},
                        Case{2, 16, 16, 16, 3, 2, 1, true}, Case{1, 7, 31, 5, 5, 2, 2, false}, Case{1, 960, 9, 12, 5, 1, 4, true}}) {
    const torch::Tensor x = torch::randn({t.n, t.c, t.h, t.w}).contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor w = torch::randn({t.c, 1, t.k, t.k});
    const torch::Tensor b = t.bias ? torch::randn({t.c}) : torch::Tensor();
    const int64_t padding = (t.k - 1) / 2 * t.dilation;
    const torch::Tensor expected = torch::conv2d(x, w, b, t.stride, padding, t.dilation, t.c);
    const torch::Tensor actual = DepthwiseConvNhwc(x, w, b, t.stride, padding, t.dilation, Activation::kNone, GetParam());
    ASSERT_EQ(actual.sizes(), expected.sizes()) << t.c << " channels, dilation " << t.dilation;
    EXPECT_TRUE(actual.is_contiguous(at::MemoryFormat::ChannelsLast));
    // Sums of k*k products in another order: float32 rounding only.
    EXPECT_LT((actual - expected).abs().max().item<double>(), 1e-4) << t.c << " channels, dilation " << t.dilation;
  }
}

TEST_P(EveryLoop, BFloat16InputGivesTheRoundedFloat32Result) {
  // Same bf16 inputs and weights, computed in float32 by libtorch, then
  // rounded once: ours may differ by the float sums' order, so by at most
  // one bfloat16 step (2^-8 relative) where a sum sits next to a rounding edge.
  torch::manual_seed(12);
  torch::NoGradGuard no_grad;
  struct Case { int64_t c, stride; bool bias; };
  for (const Case& t : {Case{960, 1, true}, Case{40, 1, true}, Case{7, 1, false}, Case{33, 2, true}}) {
    const int64_t c = t.c;
    const torch::Tensor x = torch::randn({1, c, 11, 14}).to(torch::kBFloat16).contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor w = torch::randn({c, 1, 5, 5}).to(torch::kBFloat16);
    const torch::Tensor b = t.bias ? torch::randn({c}).to(torch::kBFloat16) : torch::Tensor();
    const torch::Tensor expected =
        torch::conv2d(x.to(torch::kFloat), w.to(torch::kFloat), t.bias ? b.to(torch::kFloat) : b, t.stride, 4, 2, c);
    const torch::Tensor actual = DepthwiseConvNhwc(x, w, b, t.stride, 4, 2, Activation::kNone, GetParam());
    ASSERT_EQ(actual.sizes(), expected.sizes());
    ASSERT_EQ(actual.scalar_type(), torch::kBFloat16);
    EXPECT_TRUE(actual.is_contiguous(at::MemoryFormat::ChannelsLast));
    const torch::Tensor error = (actual.to(torch::kFloat) - expected).abs();
    EXPECT_TRUE((error <= expected.abs() * std::ldexp(1.0, -8) + 1e-6).all().item<bool>()) << c << " channels";
    // Most values are the correctly rounded result itself.
    EXPECT_GT(torch::eq(actual, expected.to(torch::kBFloat16)).to(torch::kFloat).mean().item<double>(), 0.95);
  }
}

// The activation on the float32 sums equals libtorch's activation of the
// float32 convolution; in bfloat16, within the rounding.
TEST_P(EveryLoop, AppliesTheActivationToTheSums) {
  torch::manual_seed(13);
  torch::NoGradGuard no_grad;
  for (const Activation act : {Activation::kReLU, Activation::kReLU6, Activation::kHardSwish, Activation::kHardSigmoid,
                               Activation::kSigmoid}) {
    for (const torch::ScalarType type : {torch::kFloat, torch::kBFloat16}) {
      const torch::Tensor x = (torch::randn({1, 40, 9, 21}) * 2).to(type).contiguous(at::MemoryFormat::ChannelsLast);
      const torch::Tensor w = torch::randn({40, 1, 5, 5}).to(type);
      const torch::Tensor b = torch::randn({40}).to(type);
      const torch::Tensor plain = torch::conv2d(x.to(torch::kFloat), w.to(torch::kFloat), b.to(torch::kFloat), 1, 8, 4, 40);
      torch::Tensor expected = plain.clone();
      expected = Activate(expected, act);
      const torch::Tensor actual = DepthwiseConvNhwc(x, w, b, 1, 8, 4, act, GetParam());
      ASSERT_EQ(actual.scalar_type(), type);
      // bfloat16: one rounding of the result. The sigmoid runs after the loop,
      // on the rounded sum: that rounding passes through its slope (at most 1/4).
      const double step = type == torch::kFloat ? 1e-5 : std::ldexp(1.0, -8);
      const torch::Tensor bound = act == Activation::kSigmoid ? expected.abs() + plain.abs() * 0.25 : expected.abs();
      const torch::Tensor error = (actual.to(torch::kFloat) - expected).abs();
      EXPECT_TRUE((error <= bound * step + 1e-4).all().item<bool>())
          << static_cast<int>(act) << " " << c10::toString(type) << " max error " << error.max().item<double>();
      // Not the identity: the activation changed a good share of the values.
      EXPECT_GT(torch::ne(expected, plain).to(torch::kFloat).mean().item<double>(), 0.2) << static_cast<int>(act);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(DepthwiseConvNhwc, EveryLoop, test::EveryKernelRoute(), test::KernelRouteName);

}  // namespace
}  // namespace agronav::nn

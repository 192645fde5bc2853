// The oneDNN convolution with fused activation and residual against
// libtorch's conv2d + activation + add, for the shapes the networks use.
#include "../../src/seg/nn/inference_convolution.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

using nn::Activation;
using nn::ConvolutionGeometry;
using nn::InferenceConvolution;

struct Case {
  const char* name;
  int64_t in, out, kernel;
  ConvolutionGeometry geometry;
};

const Case kCases[] = {
    {"1x1", 24, 40, 1, {1, 0, 1, 1}},
    {"3x3 stride 2", 3, 16, 3, {2, 1, 1, 1}},
    {"depthwise 5x5 dilation 2", 32, 32, 5, {1, 4, 2, 32}},
    {"depthwise 3x3 stride 2", 21, 21, 3, {2, 1, 1, 21}},
    {"grouped 3x3", 16, 32, 3, {1, 1, 1, 2}},
};

const Activation kActivations[] = {Activation::kNone,        Activation::kReLU,   Activation::kReLU6,
                                   Activation::kHardSwish,   Activation::kHardSigmoid, Activation::kSigmoid};

double RelativeMaxError(const torch::Tensor& got, const torch::Tensor& expected) {
  return (got.to(torch::kFloat) - expected.to(torch::kFloat)).abs().max().item<double>() /
         (1e-6 + expected.to(torch::kFloat).abs().max().item<double>());
}

TEST(InferenceConvolution, EqualsLibtorch) {
  torch::manual_seed(5);
  torch::NoGradGuard no_grad;
  for (const Case& c : kCases) {
    for (const torch::ScalarType type : {torch::kFloat, torch::kBFloat16}) {
      const torch::Tensor x = torch::randn({1, c.in, 19, 26}).to(type).contiguous(at::MemoryFormat::ChannelsLast);
      const torch::Tensor w = (torch::randn({c.out, c.in / c.geometry.groups, c.kernel, c.kernel}) * 0.3)
                                  .to(type)
                                  .contiguous(at::MemoryFormat::ChannelsLast);
      const torch::Tensor b = torch::randn({c.out}).to(type);
      const torch::Tensor plain = torch::conv2d(x, w, {}, c.geometry.stride, c.geometry.padding, c.geometry.dilation,
                                                c.geometry.groups);
      const torch::Tensor residual = torch::randn(plain.sizes()).to(type).contiguous(at::MemoryFormat::ChannelsLast);
      // bfloat16: libtorch rounds the convolution's output to bfloat16 before
      // the activation and the add, oneDNN after them.
      const double tolerance = type == torch::kFloat ? 1e-5 : 2e-2;
      for (const Activation act : kActivations) {
        for (const bool with_residual : {false, true}) {
          for (const bool with_bias : {false, true}) {
            const torch::Tensor r = with_residual ? residual : torch::Tensor();
            const torch::Tensor bias = with_bias ? b : torch::Tensor();
            InferenceConvolution conv;
            const torch::Tensor got = conv.Run(x, w, bias, c.geometry, act, r);
            const torch::Tensor expected = nn::ConvolutionThroughLibtorch(x, w, bias, c.geometry, act, r);
            const std::string what = std::string(c.name) + " " + c10::toString(type) + " act " +
                                     std::to_string(static_cast<int>(act)) + (with_residual ? " +residual" : "") +
                                     (with_bias ? " +bias" : "");
            ASSERT_EQ(got.sizes(), expected.sizes()) << what;
            EXPECT_EQ(got.scalar_type(), type) << what;
            EXPECT_TRUE(got.is_contiguous(at::MemoryFormat::ChannelsLast)) << what;
            EXPECT_LT(RelativeMaxError(got, expected), tolerance) << what;
            EXPECT_FALSE(conv.Implementation().empty()) << what << ": not through oneDNN";
          }
        }
      }
    }
  }
}

// The weights are reordered once per shape; a change to them (in place, or
// weights made anew each call) must reach the next call.
TEST(InferenceConvolution, FollowsChangedWeights) {
  torch::manual_seed(6);
  torch::NoGradGuard no_grad;
  const ConvolutionGeometry g{1, 1, 1, 1};
  const torch::Tensor x = torch::randn({1, 8, 11, 13}).contiguous(at::MemoryFormat::ChannelsLast);
  torch::Tensor w = torch::randn({12, 8, 3, 3});
  InferenceConvolution conv;
  const auto expect_libtorch_result = [&](const torch::Tensor& weight, bool fixed, const char* what) {
    const torch::Tensor got = conv.Run(x, weight, {}, g, Activation::kNone, {}, fixed);
    const torch::Tensor expected = torch::conv2d(x, weight, {}, 1, 1);
    EXPECT_LT(RelativeMaxError(got, expected), 1e-5) << what;
  };
  expect_libtorch_result(w, true, "first call");
  w.mul_(-2);
  expect_libtorch_result(w, true, "after an in-place change");
  for (int i = 0; i < 3; ++i) expect_libtorch_result(w * (i + 1), false, "weights made anew");
  // A new input shape makes a new plan.
  const torch::Tensor wider = torch::randn({1, 8, 7, 29}).contiguous(at::MemoryFormat::ChannelsLast);
  EXPECT_LT(RelativeMaxError(conv.Run(wider, w, {}, g, Activation::kNone), torch::conv2d(wider, w, {}, 1, 1)), 1e-5);
}

// What oneDNN does not take goes through libtorch: autograd, NCHW inputs,
// a residual that broadcasts.
TEST(InferenceConvolution, OtherCallsGoThroughLibtorch) {
  torch::manual_seed(7);
  const ConvolutionGeometry g{1, 0, 1, 1};
  const torch::Tensor w = torch::randn({6, 4, 1, 1}, torch::requires_grad());
  const torch::Tensor x_nchw = torch::randn({2, 4, 5, 7});
  {
    InferenceConvolution conv;
    const torch::Tensor y = conv.Run(x_nchw, w, {}, g, Activation::kReLU);
    EXPECT_TRUE(y.requires_grad());
    EXPECT_EQ(conv.Implementation(), "");
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor expected = torch::relu(torch::conv2d(x_nchw, w));
  for (const torch::Tensor& x : {x_nchw, x_nchw.contiguous(at::MemoryFormat::ChannelsLast)}) {
    InferenceConvolution conv;
    EXPECT_LT(RelativeMaxError(conv.Run(x, w, {}, g, Activation::kReLU), expected), 1e-5);
  }
  InferenceConvolution conv;
  const torch::Tensor x = x_nchw.contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor row = torch::randn({1, 6, 1, 1});
  EXPECT_LT(RelativeMaxError(conv.Run(x, w, {}, g, Activation::kNone, row), torch::conv2d(x, w) + row), 1e-5);
}

}  // namespace
}  // namespace agronav

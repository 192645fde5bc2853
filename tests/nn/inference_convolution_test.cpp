// The oneDNN convolution with fused activation and residual against
// libtorch's conv2d + activation + add, for the shapes the networks use.
#include "nn/inference_convolution.hpp"
#include "nn/kernel_route.hpp"  // AGRONAV_X86_KERNELS

#include "nn/kernels/quantized_map.hpp"

#include <gtest/gtest.h>

#include "agronav/precision.hpp"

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

// Skips a bfloat16 or int8 case where the route has no oneDNN kernel for it
// (the product does not run that precision there: precision.hpp).
constexpr const char* kNoBFloat16 = "no bfloat16 units on this route: oneDNN has no fast bf16 convolution, bf16 runs fp32";
constexpr const char* kNoInt8Dot =
    "no int8 dot products (VNNI) on this route: oneDNN's int8 convolutions halve signed weights there, int8 runs as "
    "float";

void ExpectEqualsLibtorch(torch::ScalarType type) {
  torch::manual_seed(5);
  torch::NoGradGuard no_grad;
  for (const Case& c : kCases) {
    {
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
            EXPECT_LT(RelativeMaxError(got, expected), tolerance) << what << " (" << conv.Implementation() << ")";
#if AGRONAV_X86_KERNELS
            // x86 has oneDNN kernels at every level; elsewhere (aarch64
            // without SVE) only its reference ones, refused for libtorch's.
            EXPECT_FALSE(conv.Implementation().empty()) << what << ": not through oneDNN";
#endif
          }
        }
      }
    }
  }
}

TEST(InferenceConvolution, EqualsLibtorch) { ExpectEqualsLibtorch(torch::kFloat); }

TEST(InferenceConvolution, BFloat16EqualsLibtorch) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << kNoBFloat16;
  ExpectEqualsLibtorch(torch::kBFloat16);
}

// The weights are reordered once per shape; a change to them (in place, or
// a new input scale each call) must reach the next call.
TEST(InferenceConvolution, FollowsChangedWeights) {
  torch::manual_seed(6);
  torch::NoGradGuard no_grad;
  const ConvolutionGeometry g{1, 1, 1, 1};
  const torch::Tensor x = torch::randn({1, 8, 11, 13}).contiguous(at::MemoryFormat::ChannelsLast);
  torch::Tensor w = torch::randn({12, 8, 3, 3});
  InferenceConvolution conv;
  const auto expect_libtorch_result = [&](const torch::Tensor& scale, const char* what) {
    const torch::Tensor got = conv.Run(x, w, {}, g, Activation::kNone, {}, scale);
    const torch::Tensor applied = scale.defined() ? w * scale.view({1, -1, 1, 1}) : w;
    EXPECT_LT(RelativeMaxError(got, torch::conv2d(x, applied, {}, 1, 1)), 1e-5) << what;
  };
  expect_libtorch_result({}, "first call");
  w.mul_(-2);
  expect_libtorch_result({}, "after an in-place change");
  for (int i = 0; i < 3; ++i) expect_libtorch_result(torch::rand({1, 8, 1, 1}), "a new input scale");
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

// int8 maps: oneDNN's int8 kernels (or libtorch's route) against the float32
// convolution of the same integers' values and of the weights quantized the
// same way, for each shape, activation, residual (itself int8), bias and
// output (int8 or float). The one rounding left is the output's: within half a step of its
// scale (plus float32 noise); a float output agrees to float32 rounding.
TEST(InferenceConvolution, Int8MapsEqualTheirValuesConvolved) {
  if (!CpuHasInt8DotProducts()) GTEST_SKIP() << kNoInt8Dot;
  torch::manual_seed(8);
  torch::NoGradGuard no_grad;
  for (const Case& c : kCases) {
    const torch::Tensor xf = torch::randn({1, c.in, 19, 26}).contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor w = (torch::randn({c.out, c.in / c.geometry.groups, c.kernel, c.kernel}) * 0.3)
                                .contiguous(at::MemoryFormat::ChannelsLast);
    const torch::Tensor b = torch::randn({c.out});
    // The weights as int8 sees them: per output channel, largest -> 127.
    const torch::Tensor step = w.abs().amax({1, 2, 3}, true) / 127;
    const torch::Tensor wq = (w / step).round() * step;
    for (const bool unsigned_input : {false, true}) {
      const torch::Tensor x = unsigned_input ? nn::EmptyInt8(xf.sizes(), 0.02f, true).copy_(
                                                   torch::quantize_per_tensor(xf.relu(), 0.02, 0, torch::kQUInt8))
                                             : nn::QuantizeMap(xf, 0.03f);
      const torch::Tensor plain = torch::conv2d(x.dequantize(), wq, {}, c.geometry.stride, c.geometry.padding,
                                                c.geometry.dilation, c.geometry.groups);
      const torch::Tensor residual = nn::QuantizeMap(torch::randn(plain.sizes()), 0.025f);
      for (const Activation act : kActivations) {
        for (const bool with_residual : {false, true}) {
          for (const bool with_bias : {false, true}) {
            for (const float output_scale : {0.0f, 0.05f}) {
              const torch::Tensor r = with_residual ? residual : torch::Tensor();
              const torch::Tensor bias = with_bias ? b : torch::Tensor();
              InferenceConvolution conv;
              const torch::Tensor got = conv.Run(x, w, bias, c.geometry, act, r, {}, output_scale);
              torch::Tensor expected = plain + (with_bias ? b.view({1, -1, 1, 1}) : torch::zeros({1}));
              if (with_residual) expected = expected + residual.dequantize();
              expected = nn::Activate(expected, act);
              const std::string what = std::string(c.name) + (unsigned_input ? " u8" : " s8") + " act " +
                                       std::to_string(static_cast<int>(act)) + (with_residual ? " +residual" : "") +
                                       (with_bias ? " +bias" : "") + (output_scale > 0 ? " int8 out" : " float out");
              ASSERT_EQ(got.sizes(), expected.sizes()) << what;
              EXPECT_TRUE(got.is_contiguous(at::MemoryFormat::ChannelsLast)) << what;
              // What MobileNetV3 asks of int8 runs in oneDNN: other
              // combinations may take libtorch's route (oneDNN 2.6 errs with
              // more than two post-ops on int8, and has no fast grouped
              // kernel with a sigmoid).
              const bool network_case = (!with_residual || act == Activation::kNone) &&
                                        act != Activation::kHardSigmoid && act != Activation::kSigmoid;
              if (network_case) {
    #if AGRONAV_X86_KERNELS
            // x86 has oneDNN kernels at every level; elsewhere (aarch64
            // without SVE) only its reference ones, refused for libtorch's.
            EXPECT_FALSE(conv.Implementation().empty()) << what << ": not through oneDNN";
#endif
              }
              if (output_scale > 0) {
                ASSERT_TRUE(got.is_quantized()) << what;
                EXPECT_EQ(got.scalar_type(), nn::NeverNegative(act) ? torch::kQUInt8 : torch::kQInt8) << what;
                EXPECT_FLOAT_EQ(got.q_scale(), output_scale) << what;
                // Saturation: the int8 range clips what lies beyond it.
                const double lowest = nn::NeverNegative(act) ? 0.0 : -128 * output_scale;
                const torch::Tensor clipped = expected.clamp(lowest, (nn::NeverNegative(act) ? 255 : 127) * output_scale);
                EXPECT_LE((got.dequantize() - clipped).abs().max().item<double>(), 0.5 * output_scale + 1e-4) << what;
              } else {
                EXPECT_EQ(got.scalar_type(), torch::kFloat) << what;
                EXPECT_LT(RelativeMaxError(got, expected), 1e-5) << what;
              }
              // libtorch's route gives the same.
              const torch::Tensor route = nn::ConvolutionThroughLibtorch(x, wq, bias, c.geometry, act, r, {}, output_scale);
              EXPECT_LE((nn::Values(got, torch::kFloat) - nn::Values(route, torch::kFloat)).abs().max().item<double>(),
                        (output_scale > 0 ? output_scale : 0.0) + 1e-4 * (1 + expected.abs().max().item<double>()))
                  << what << " (libtorch route)";
            }
          }
        }
      }
    }
  }
}

// A float32 residual to a bfloat16 convolution is added in bfloat16, inside
// oneDNN (it is cast to x's type before it is handed over).
TEST(InferenceConvolution, ResidualOfAnotherFloatType) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << kNoBFloat16;
  torch::manual_seed(12);
  torch::NoGradGuard no_grad;
  const ConvolutionGeometry g{1, 0, 1, 1};
  const torch::Tensor x = torch::randn({1, 16, 7, 9}).to(torch::kBFloat16).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor w = torch::randn({16, 16, 1, 1}).to(torch::kBFloat16).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor r = torch::randn({1, 16, 7, 9}).contiguous(at::MemoryFormat::ChannelsLast);
  InferenceConvolution conv;
  const torch::Tensor got = conv.Run(x, w, {}, g, Activation::kNone, r);
  EXPECT_FALSE(conv.Implementation().empty());
  EXPECT_EQ(got.scalar_type(), torch::kBFloat16);
  EXPECT_LT(RelativeMaxError(got, torch::conv2d(x.to(torch::kFloat), w.to(torch::kFloat)) + r), 2e-2);
}

// int8 and float maps mixed (a model whose layers are not all calibrated):
// x and residual of different kinds take libtorch's route, with the same
// result.
TEST(InferenceConvolution, Int8AndFloatMapsMixed) {
  torch::manual_seed(10);
  torch::NoGradGuard no_grad;
  const ConvolutionGeometry g{1, 0, 1, 1};
  const torch::Tensor xf = torch::randn({1, 16, 7, 9}).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor w = torch::randn({16, 16, 1, 1});
  const torch::Tensor xq = nn::QuantizeMap(xf, 0.03f), rf = torch::randn({1, 16, 7, 9}).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor rq = nn::QuantizeMap(rf, 0.03f);
  for (const auto& [x, r, scale] : {std::tuple{xq, rf, 0.05f}, std::tuple{xf, rq, 0.0f}, std::tuple{xq, rf, 0.0f}}) {
    InferenceConvolution conv;
    const torch::Tensor got = conv.Run(x, w, {}, g, Activation::kNone, r, {}, scale);
    const torch::Tensor expected = nn::ConvolutionThroughLibtorch(x, w, {}, g, Activation::kNone, r, {}, scale);
    EXPECT_EQ(got.is_quantized(), x.is_quantized() && scale > 0);
    EXPECT_LT(RelativeMaxError(nn::Values(got, torch::kFloat), nn::Values(expected, torch::kFloat)), 1e-5);
  }
}

// An input scale on int8 weights keeps the weights' own scales: the result
// is that of the scaled weights rounded on those scales.
TEST(InferenceConvolution, Int8InputScaleKeepsTheWeightScales) {
  if (!CpuHasInt8DotProducts()) GTEST_SKIP() << kNoInt8Dot;
  torch::manual_seed(9);
  torch::NoGradGuard no_grad;
  const ConvolutionGeometry g{1, 0, 1, 1};
  const torch::Tensor x = nn::QuantizeMap(torch::randn({1, 32, 9, 10}), 0.03f);
  const torch::Tensor w = torch::randn({16, 32, 1, 1});
  const torch::Tensor step = w.abs().amax({1, 2, 3}, true) / 127;
  InferenceConvolution conv;
  for (int i = 0; i < 3; ++i) {
    const torch::Tensor scale = torch::rand({1, 32, 1, 1});
    const torch::Tensor wq = (w * scale.view({1, -1, 1, 1}) / step).round() * step;
    const torch::Tensor got = conv.Run(x, w, {}, g, Activation::kNone, {}, scale);
    EXPECT_LT(RelativeMaxError(got, torch::conv2d(x.dequantize(), wq)), 1e-5) << "call " << i;
  }
}

}  // namespace
}  // namespace agronav

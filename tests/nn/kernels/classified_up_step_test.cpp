#include "nn/kernels/classified_up_step.hpp"

#include <gtest/gtest.h>

#include "agronav/precision.hpp"
#include "nn/kernels/quantized_map.hpp"
#include "nn_test_support.hpp"

namespace agronav {
namespace {

namespace F = torch::nn::functional;

// The step as libtorch's operators compute it, in float64 on the maps' values.
torch::Tensor Reference(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse,
                        const torch::Tensor& classifier_weight, const torch::Tensor& classifier_bias) {
  const auto d = torch::kDouble;
  const torch::Tensor resized = F::interpolate(coarse.to(d), F::InterpolateFuncOptions()
                                                                 .size(std::vector<int64_t>{skip.size(2), skip.size(3)})
                                                                 .mode(torch::kBilinear)
                                                                 .align_corners(false));
  const torch::Tensor h = torch::relu(F::conv2d(nn::Values(skip, d).to(d), skip_weight.to(d)) + resized);
  return F::conv2d(h, classifier_weight.to(d), F::Conv2dFuncOptions().bias(classifier_bias.to(d)));
}

torch::Tensor RoundedToBFloat16(const torch::Tensor& t) {
  return t.to(torch::kFloat).to(torch::kBFloat16).to(torch::kDouble);
}

// The ReLU's output with bfloat16 products, in float64: the skip weights
// (times an int8 map's scale) rounded to bfloat16.
torch::Tensor BFloat16Hidden(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse) {
  const auto d = torch::kDouble;
  const double scale = skip.is_quantized() ? skip.q_scale() : 1.0;
  const torch::Tensor values = skip.is_quantized() ? skip.int_repr().to(d) : skip.to(d);
  const torch::Tensor resized = F::interpolate(coarse.to(d), F::InterpolateFuncOptions()
                                                                 .size(std::vector<int64_t>{skip.size(2), skip.size(3)})
                                                                 .mode(torch::kBilinear)
                                                                 .align_corners(false));
  return torch::relu(F::conv2d(values, RoundedToBFloat16(skip_weight.to(d) * scale)) + resized);
}

// The step with bfloat16 products: the ReLU's output rounded to bfloat16
// (through float32, as the kernel rounds its float32 sums), the classifier's
// weights too.
torch::Tensor BFloat16Reference(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse,
                                const torch::Tensor& classifier_weight, const torch::Tensor& classifier_bias) {
  return F::conv2d(RoundedToBFloat16(BFloat16Hidden(skip, skip_weight, coarse)), RoundedToBFloat16(classifier_weight),
                   F::Conv2dFuncOptions().bias(classifier_bias.to(torch::kDouble)));
}

// Every route the CPU can run (test::KernelRouteTest).
class ClassifiedUpStepLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, ClassifiedUpStepLoop, test::EveryKernelRoute(), test::KernelRouteName);

// Exact doubling, the odd sizes of frames that do not halve evenly, a shrink
// and equal sizes; channel counts of 1 to 8 vectors and one the AVX-512 loop
// leaves to the portable one (40), and one that is not a multiple of 8 (20:
// the plain loop's eight-channel vectors and its tail); 1, 8 (the Agronav classes), 11, 16 and 19
// classes (the AVX-512 loop's two reductions, and again the portable loop);
// a batch of two; odd and even widths (pixels in pairs and one left over);
// an odd count of skip channels (bfloat16 products take them in pairs).
TEST_P(ClassifiedUpStepLoop, IsLibtorchsSkipConvolutionResizeAddReluAndClassifier) {
  torch::manual_seed(21);
  const auto cl = at::MemoryFormat::ChannelsLast;
  struct Case {
    int64_t h, w, coarse_h, coarse_w, skip_channels, channels, classes;
  };
  for (const Case& k : {Case{36, 44, 18, 22, 16, 128, 8}, Case{35, 45, 18, 23, 16, 128, 8}, Case{9, 12, 18, 23, 3, 32, 11},
                        Case{7, 5, 7, 5, 5, 16, 1}, Case{12, 9, 6, 5, 16, 48, 16}, Case{10, 14, 5, 7, 7, 40, 8},
                        Case{8, 10, 4, 5, 16, 128, 19}, Case{6, 7, 3, 4, 2, 112, 13},
                        Case{11, 13, 6, 7, 7, 64, 16}, Case{9, 11, 5, 6, 3, 20, 8}}) {
    const std::string what = std::to_string(k.h) + "x" + std::to_string(k.w) + " from " + std::to_string(k.coarse_h) +
                             "x" + std::to_string(k.coarse_w) + ", " + std::to_string(k.skip_channels) + " -> " +
                             std::to_string(k.channels) + " -> " + std::to_string(k.classes);
    const torch::Tensor skip = torch::randn({2, k.skip_channels, k.h, k.w}).contiguous(cl);
    const torch::Tensor coarse = torch::randn({2, k.channels, k.coarse_h, k.coarse_w}).contiguous(cl);
    const torch::Tensor skip_weight = torch::randn({k.channels, k.skip_channels, 1, 1}) / 4;
    const torch::Tensor classifier_weight = torch::randn({k.classes, k.channels, 1, 1}) / 8;
    const torch::Tensor classifier_bias = torch::randn({k.classes});
    auto check = [&](const torch::Tensor& s, const torch::Tensor& c, const std::string& types) {
      const torch::Tensor out = nn::ClassifiedUpStep(s, skip_weight, c, classifier_weight, classifier_bias, GetParam());
      ASSERT_EQ(out.sizes(), (torch::IntArrayRef{2, k.classes, k.h, k.w})) << what;
      EXPECT_EQ(out.scalar_type(), torch::kFloat);
      EXPECT_TRUE(out.is_contiguous(cl));
      if (!nn::ClassifiedUpStepTakesBFloat16(s, c, k.classes, GetParam())) {
        const torch::Tensor expected = Reference(s, skip_weight, c, classifier_weight, classifier_bias);
        EXPECT_LT((out.to(torch::kDouble) - expected).abs().max().item<double>(), 1e-4) << what << ", " << types;
        return;
      }
      // bfloat16 products: where a ReLU output lies within float32 rounding
      // of a bfloat16 rounding boundary, kernel and reference may round it
      // apart (one bfloat16 step, times a classifier weight); rare, so the
      // mean error stays far below the 5e-3 that float32 products give here.
      const torch::Tensor error =
          (out.to(torch::kDouble) - BFloat16Reference(s, skip_weight, c, classifier_weight, classifier_bias)).abs();
      EXPECT_LT(error.max().item<double>(), 2e-2) << what << ", " << types;
      EXPECT_LT(error.mean().item<double>(), 1e-4) << what << ", " << types;
    };
    check(skip, coarse, "float32");
    // bfloat16 maps: computed in float32 on their values, so the same bound.
    check(skip.to(torch::kBFloat16), coarse.to(torch::kBFloat16), "bfloat16");
    check(skip.to(torch::kBFloat16), coarse, "bfloat16 skip, float32 coarse");
    // int8 maps: the scale goes into the weights.
    check(nn::QuantizeMap(skip, 0.03f), coarse, "int8 skip");
    check(nn::QuantizeMap(skip, 0.03f), coarse.to(torch::kBFloat16), "int8 skip, bfloat16 coarse");
    check(torch::quantize_per_tensor(skip.relu(), 0.02, 0, torch::kQUInt8).contiguous(cl), coarse.to(torch::kBFloat16),
          "uint8 skip, bfloat16 coarse");
  }
}

// An int8 or bf16 network's last up-step (16 -> 128 -> 8) takes bfloat16
// products on a CPU with bfloat16 units: the case above covers that loop.
TEST(ClassifiedUpStep, NetworksStepTakesBFloat16ProductsWhereTheCpuHasThem) {
  const auto cl = at::MemoryFormat::ChannelsLast;
  const torch::Tensor skip = torch::randn({1, 16, 8, 10}).contiguous(cl);
  const torch::Tensor coarse = torch::randn({1, 128, 4, 5}).to(torch::kBFloat16).contiguous(cl);
  EXPECT_EQ(nn::ClassifiedUpStepTakesBFloat16(nn::QuantizeMap(skip, 0.1f), coarse, 8), CpuHasBFloat16());
  EXPECT_EQ(nn::ClassifiedUpStepTakesBFloat16(skip.to(torch::kBFloat16), coarse, 8), CpuHasBFloat16());
  EXPECT_FALSE(nn::ClassifiedUpStepTakesBFloat16(skip, coarse, 8));  // a float32 map
  EXPECT_FALSE(nn::ClassifiedUpStepTakesBFloat16(skip.to(torch::kBFloat16), coarse, 8, nn::KernelRoute::kAvx512));
}

// The steps before the last: relu(skip conv + resized coarse), rounded once to
// bfloat16, against the bfloat16-rounded reference of the step before the
// classifier: within one bfloat16 step where float32 and float64 sums round
// apart (plus 1e-4 near 0, where the ReLU meets their difference), and in
// most places equal. Shapes that halve evenly and not, skip channels even
// and odd, 32 to 128 channels, int8 (both signs) and bfloat16 skips.
TEST(RefinedUpStep, IsTheReluOfSkipConvolutionPlusResizedCoarseInBFloat16) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "RefinedUpStep needs bfloat16 dot products";
  torch::manual_seed(23);
  const auto cl = at::MemoryFormat::ChannelsLast;
  struct Case {
    int64_t h, w, coarse_h, coarse_w, skip_channels, channels;
  };
  for (const Case& k : {Case{36, 44, 18, 22, 16, 128}, Case{35, 45, 18, 23, 16, 128}, Case{11, 13, 6, 7, 7, 64},
                        Case{8, 9, 4, 5, 5, 32}, Case{10, 12, 5, 6, 16, 96}}) {
    const std::string what = std::to_string(k.h) + "x" + std::to_string(k.w) + ", " + std::to_string(k.skip_channels) +
                             " -> " + std::to_string(k.channels);
    const torch::Tensor values = torch::randn({2, k.skip_channels, k.h, k.w}).contiguous(cl);
    const torch::Tensor coarse = torch::randn({2, k.channels, k.coarse_h, k.coarse_w}).to(torch::kBFloat16).contiguous(cl);
    const torch::Tensor skip_weight = torch::randn({k.channels, k.skip_channels, 1, 1}) / 4;
    for (const torch::Tensor& skip : {nn::QuantizeMap(values, 0.03f), values.to(torch::kBFloat16),
                                      torch::quantize_per_tensor(values.relu(), 0.02, 0, torch::kQUInt8).contiguous(cl)}) {
      ASSERT_TRUE(nn::RefinedUpStepTakes(skip, coarse)) << what;
      const torch::Tensor out = nn::RefinedUpStep(skip, skip_weight, coarse);
      ASSERT_EQ(out.sizes(), (torch::IntArrayRef{2, k.channels, k.h, k.w})) << what;
      EXPECT_EQ(out.scalar_type(), torch::kBFloat16);
      EXPECT_TRUE(out.is_contiguous(cl));
      // The reference up to the ReLU: a classifier that is the identity.
      const torch::Tensor identity = torch::eye(k.channels).view({k.channels, k.channels, 1, 1});
      const torch::Tensor expected = BFloat16Reference(skip, skip_weight, coarse, identity, torch::zeros({k.channels}));
      const torch::Tensor error = (out.to(torch::kDouble) - expected).abs();
      EXPECT_TRUE((error <= expected.abs() / 128 + 1e-4).all().item<bool>()) << what;
      EXPECT_LT(error.gt(0).to(torch::kDouble).mean().item<double>(), 0.01) << what;
    }
  }
  // A float32 map is not taken.
  EXPECT_FALSE(nn::RefinedUpStepTakes(torch::randn({1, 16, 4, 4}).contiguous(cl),
                                      torch::randn({1, 32, 2, 2}).to(torch::kBFloat16).contiguous(cl)));
}

// With an output scale: an int8 map (kQUInt8) of that scale whose integers
// are the float64 reference's ReLU output on that scale, rounded and
// saturating at 255 (a scale small enough that the largest do), within one
// step where float32 and float64 sums round apart, and in most places equal.
TEST(RefinedUpStep, Int8OutputIsTheReluRoundedOntoItsScale) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "RefinedUpStep needs bfloat16 dot products";
  torch::manual_seed(24);
  const auto cl = at::MemoryFormat::ChannelsLast;
  for (const int64_t channels : {32, 128}) {
    const torch::Tensor skip = nn::QuantizeMap(torch::randn({2, 16, 35, 45}).contiguous(cl), 0.03f);
    const torch::Tensor coarse = torch::randn({2, channels, 18, 23}).to(torch::kBFloat16).contiguous(cl);
    const torch::Tensor skip_weight = torch::randn({channels, 16, 1, 1}) / 4;
    const torch::Tensor hidden = BFloat16Hidden(skip, skip_weight, coarse);
    const float scale = static_cast<float>(hidden.max().item<double>() / 300);
    const torch::Tensor out = nn::RefinedUpStep(skip, skip_weight, coarse, scale);
    ASSERT_EQ(out.sizes(), hidden.sizes());
    EXPECT_EQ(out.scalar_type(), torch::kQUInt8);
    EXPECT_FLOAT_EQ(out.q_scale(), scale);
    EXPECT_EQ(out.q_zero_point(), 0);
    EXPECT_TRUE(out.is_contiguous(cl));
    const torch::Tensor expected = (hidden / scale).round().clamp(0, 255);
    const torch::Tensor error = (out.int_repr().to(torch::kDouble) - expected).abs();
    EXPECT_LE(error.max().item<double>(), 1.0) << channels;
    EXPECT_LT(error.gt(0).to(torch::kDouble).mean().item<double>(), 0.01) << channels;
    EXPECT_GT(expected.eq(255).sum().item<int64_t>(), 0);  // the case saturates
    EXPECT_GT(expected.eq(0).to(torch::kDouble).mean().item<double>(), 0.2);  // and the ReLU clips
  }
}

// Maps in the planar layout are taken as well (copied to channels-last).
TEST(ClassifiedUpStep, PlanarMapsGiveTheSameLogits) {
  torch::manual_seed(22);
  const torch::Tensor skip = torch::randn({1, 16, 10, 12}), coarse = torch::randn({1, 32, 5, 6});
  const torch::Tensor skip_weight = torch::randn({32, 16, 1, 1}), classifier_weight = torch::randn({8, 32, 1, 1});
  const torch::Tensor bias = torch::randn({8});
  const torch::Tensor planar = nn::ClassifiedUpStep(skip, skip_weight, coarse, classifier_weight, bias);
  const auto cl = at::MemoryFormat::ChannelsLast;
  const torch::Tensor nhwc =
      nn::ClassifiedUpStep(skip.contiguous(cl), skip_weight, coarse.contiguous(cl), classifier_weight, bias);
  EXPECT_TRUE(torch::equal(planar, nhwc));
  EXPECT_LT((planar.to(torch::kDouble) - Reference(skip, skip_weight, coarse, classifier_weight, bias)).abs().max().item<double>(),
            1e-4);
}

// By hand: one skip channel, one coarse pixel (so the resize is a constant),
// two channels and one class. h = relu(w_s * s + coarse) per channel.
TEST(ClassifiedUpStep, HandComputedPixel) {
  const torch::Tensor skip = torch::tensor({1.0f, -2.0f}).view({1, 1, 1, 2});
  const torch::Tensor coarse = torch::tensor({0.5f, 1.0f}).view({1, 2, 1, 1});
  const torch::Tensor skip_weight = torch::tensor({2.0f, 1.0f}).view({2, 1, 1, 1});
  const torch::Tensor classifier_weight = torch::tensor({1.0f, -3.0f}).view({1, 2, 1, 1});
  const torch::Tensor bias = torch::tensor({0.25f});
  for (const nn::KernelRoute route : nn::AllKernelRoutes()) {
    if (!nn::CanRun(route)) continue;
    const torch::Tensor out = nn::ClassifiedUpStep(skip, skip_weight, coarse, classifier_weight, bias, route);
    // Pixel 1: h = relu(2 + 0.5, 1 + 1) = (2.5, 2): 2.5 - 6 + 0.25 = -3.25.
    // Pixel 2: h = relu(-4 + 0.5, -2 + 1) = (0, 0): 0.25.
    EXPECT_FLOAT_EQ(out[0][0][0][0].item<float>(), -3.25f);
    EXPECT_FLOAT_EQ(out[0][0][0][1].item<float>(), 0.25f);
  }
}

}  // namespace
}  // namespace agronav

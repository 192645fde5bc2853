// The squeeze-and-excitation scale from the channel means, at inference.
#include "nn/kernels/excitation_scale.hpp"

#include <gtest/gtest.h>

#include "nn/layers.hpp"
#include "nn_test_support.hpp"

namespace agronav {
namespace {

namespace F = torch::nn::functional;

// libtorch's two 1x1 convolutions, ReLU and hard sigmoid, in float64.
torch::Tensor Reference(const torch::Tensor& means, const torch::Tensor& w1, const torch::Tensor& b1,
                        const torch::Tensor& w2, const torch::Tensor& b2) {
  const auto d = torch::kDouble;
  const torch::Tensor hidden = torch::relu(F::conv2d(means.to(d), w1.to(d), F::Conv2dFuncOptions().bias(b1.to(d))));
  return torch::hardsigmoid(F::conv2d(hidden, w2.to(d), F::Conv2dFuncOptions().bias(b2.to(d))));
}

// By hand, two images: C = 3, S = 1. Image 0: hidden relu(1 + 1 - 1) = 1,
// then (2.5 + 3) / 6, (-1 + 3) / 6 and 10 saturating at 1; image 1: the
// ReLU clips (1 * -1 - 1 < 0), leaving the biases: 3.5 / 6, 3 / 6, 3 / 6.
TEST(ExcitationScale, HandComputed) {
  const torch::Tensor means = torch::tensor({1.0f, 0.5f, 7.0f, -1.0f, 0.0f, 7.0f}).view({2, 3, 1, 1});
  const torch::Tensor w1 = torch::tensor({1.0f, 2.0f, 0.0f}).view({1, 3, 1, 1}), b1 = torch::tensor({-1.0f});
  const torch::Tensor w2 = torch::tensor({2.0f, -1.0f, 10.0f}).view({3, 1, 1, 1}), b2 = torch::tensor({0.5f, 0.0f, 0.0f});
  const torch::Tensor scale = nn::ExcitationScale(means, w1, b1, w2, b2);
  ASSERT_EQ(scale.sizes(), (torch::IntArrayRef{2, 3, 1, 1}));
  const torch::Tensor expected =
      torch::tensor({5.5f / 6, 2.0f / 6, 1.0f, 3.5f / 6, 3.0f / 6, 3.0f / 6}).view({2, 3, 1, 1});
  EXPECT_TRUE(torch::allclose(scale, expected, 1e-6, 1e-6)) << scale;
}

// Against libtorch: channel and squeezed counts with and without a partial
// last 16 (MobileNetV3-Small's largest block, 576 -> 144, among them),
// channels-last weights; float32 within float32 rounding, bfloat16 weights
// and means within the output's bfloat16 step.
class ExcitationScaleLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, ExcitationScaleLoop, test::EveryKernelRoute(), test::KernelRouteName);

TEST_P(ExcitationScaleLoop, EqualsLibtorchsLayers) {
  torch::manual_seed(31);
  const auto cl = at::MemoryFormat::ChannelsLast;
  for (const auto& [c, s] : {std::pair<int64_t, int64_t>{40, 12}, {16, 8}, {576, 144}, {7, 3}}) {
    const torch::Tensor means = torch::randn({1, c, 1, 1});
    const torch::Tensor w1 = (torch::randn({s, c, 1, 1}) / std::sqrt(c)).contiguous(cl), b1 = torch::randn({s}) / 4;
    const torch::Tensor w2 = (torch::randn({c, s, 1, 1}) * 2 / std::sqrt(s)).contiguous(cl), b2 = torch::randn({c}) * 3;
    const torch::Tensor expected = Reference(means, w1, b1, w2, b2);
    const torch::Tensor got = nn::ExcitationScale(means, w1, b1, w2, b2, GetParam());
    EXPECT_EQ(got.scalar_type(), torch::kFloat);
    EXPECT_LT((got.to(torch::kDouble) - expected).abs().max().item<double>(), 1e-5) << c << " -> " << s;
    // Not a trivial case: the hard sigmoid's both ends and its middle occur.
    EXPECT_GT(expected.eq(0).sum().item<int64_t>() + expected.eq(1).sum().item<int64_t>(), 0) << c;
    EXPECT_GT(expected.gt(0.1).logical_and(expected.lt(0.9)).sum().item<int64_t>(), 0) << c;

    auto bf = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
    const torch::Tensor expected_bf16 = Reference(bf(means), bf(w1), bf(b1), bf(w2), bf(b2));
    const torch::Tensor got_bf16 = nn::ExcitationScale(bf(means), bf(w1), bf(b1), bf(w2), bf(b2), GetParam());
    EXPECT_EQ(got_bf16.scalar_type(), torch::kBFloat16);
    EXPECT_LT((got_bf16.to(torch::kDouble) - expected_bf16).abs().max().item<double>(), 1.0 / 256) << c;
    // Float32 means into bfloat16 weights (an int8 map's means).
    const torch::Tensor mixed = nn::ExcitationScale(means, bf(w1), bf(b1), bf(w2), bf(b2), GetParam());
    EXPECT_LT((mixed.to(torch::kDouble) - Reference(means, bf(w1), bf(b1), bf(w2), bf(b2))).abs().max().item<double>(),
              1.0 / 256)
        << c;
  }
}

// The block's inference route (the channel means and this loop) gives its
// training route's scale.
TEST(ExcitationScale, IsTheBlocksScaleAtInference) {
  torch::manual_seed(32);
  nn::SqueezeExcite block(24, 8);
  for (auto& p : block->parameters()) p.data().normal_(0, 0.5);
  block->eval();
  const torch::Tensor x = torch::randn({2, 24, 9, 11}).contiguous(at::MemoryFormat::ChannelsLast) + 0.5;
  const torch::Tensor trained_route = block->Scale(x).detach();
  torch::NoGradGuard no_grad;
  const torch::Tensor inference_route = block->Scale(x);
  EXPECT_LT((inference_route - trained_route).abs().max().item<double>(), 1e-5);
  EXPECT_GT(trained_route.std().item<double>(), 0.05);
}

}  // namespace
}  // namespace agronav

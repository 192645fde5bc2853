#include "nn/kernels/channel_mean.hpp"

#include <gtest/gtest.h>

#include "nn_test_support.hpp"

namespace agronav {
namespace {

// By hand: channel k of a 2x3 map holds k * 10 + (0 .. 5); its mean is
// k * 10 + 2.5, in both types (exact in bfloat16 for these values).
TEST(ChannelMean, HandComputed) {
  const torch::Tensor ramp = torch::arange(6, torch::kFloat).view({1, 1, 2, 3});
  const torch::Tensor x = (ramp + torch::arange(3, torch::kFloat).view({1, 3, 1, 1}) * 10).contiguous(at::MemoryFormat::ChannelsLast);
  for (const torch::ScalarType type : {torch::kFloat, torch::kBFloat16}) {
    const torch::Tensor mean = nn::ChannelMean(x.to(type));
    ASSERT_EQ(mean.sizes(), (std::vector<int64_t>{1, 3, 1, 1}));
    EXPECT_EQ(mean.scalar_type(), type);
    EXPECT_TRUE(mean.to(torch::kFloat).flatten().equal(torch::tensor({2.5f, 12.5f, 22.5f})));
  }
}

// Every route the CPU can run (test::KernelRouteTest).
class ChannelMeanLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, ChannelMeanLoop, test::EveryKernelRoute(), test::KernelRouteName);

// Against libtorch's pooling: a channel count that is not a multiple of 16,
// a map of many chunks of pixels with a partial last one, two batch items,
// bfloat16 to within its rounding; planar maps take libtorch's path.

TEST_P(ChannelMeanLoop, IsAdaptiveAveragePooling) {
  torch::manual_seed(13);
  const auto cl = at::MemoryFormat::ChannelsLast;
  for (const auto& shape : {std::vector<int64_t>{2, 21, 7, 9}, std::vector<int64_t>{1, 960, 45, 80},
                            std::vector<int64_t>{2, 40, 33, 17}}) {
    const torch::Tensor x = torch::randn(shape) + 0.5;
    const torch::Tensor expected = torch::adaptive_avg_pool2d(x, {1, 1});
    EXPECT_TRUE(torch::allclose(nn::ChannelMean(x.contiguous(cl), GetParam()), expected, 1e-5, 1e-6)) << shape;
    EXPECT_TRUE(torch::allclose(nn::ChannelMean(x), expected)) << shape;
    const torch::Tensor xb = x.to(torch::kBFloat16).contiguous(cl);
    const torch::Tensor expected_b = torch::adaptive_avg_pool2d(xb.to(torch::kFloat), {1, 1});
    const torch::Tensor mean_b = nn::ChannelMean(xb, GetParam());
    EXPECT_EQ(mean_b.scalar_type(), torch::kBFloat16);
    EXPECT_TRUE(((mean_b.to(torch::kFloat) - expected_b).abs() <= expected_b.abs() / 256 + 1e-6).all().item<bool>()) << shape;
  }
}

// int8 maps: the mean of their values, in float32.
// Random maps, and maps at the ends of the integer range (the AVX-512 loop
// sums 256 pixels in 16 bits: -128 and 255 everywhere are its extremes);
// channel counts below one vector, of several, and with a part left over;
// pixel counts of one partial chunk and of several chunks.
TEST_P(ChannelMeanLoop, Int8MapsGiveTheMeanOfTheirValues) {
  torch::manual_seed(14);
  for (const auto& shape : {std::vector<int64_t>{1, 37, 11, 23}, std::vector<int64_t>{2, 150, 19, 31}}) {
    const torch::Tensor x = torch::randn(shape);
    for (const auto type : {torch::kQInt8, torch::kQUInt8}) {
      const bool never_negative = type == torch::kQUInt8;
      const torch::Tensor extreme = torch::full(shape, never_negative ? 255 * 0.02 : -128 * 0.02);
      for (const torch::Tensor& values : {never_negative ? x.relu() : x, extreme}) {
        const torch::Tensor q = torch::quantize_per_tensor(values, 0.02, 0, type).contiguous(at::MemoryFormat::ChannelsLast);
        const torch::Tensor mean = nn::ChannelMean(q, GetParam());
        EXPECT_EQ(mean.scalar_type(), torch::kFloat);
        EXPECT_TRUE(torch::allclose(mean, torch::adaptive_avg_pool2d(q.dequantize(), {1, 1}), 1e-5, 1e-6))
            << c10::toString(type) << " " << shape[1] << " channels";
      }
    }
  }
}

}  // namespace
}  // namespace agronav

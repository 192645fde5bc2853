// int8 maps: the rounding of float maps onto them.
#include "nn/kernels/quantized_map.hpp"

#include <gtest/gtest.h>

#include "nn_test_support.hpp"

namespace agronav {
namespace {

// Every route the CPU can run (test::KernelRouteTest).
class QuantizeMapLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, QuantizeMapLoop, test::EveryKernelRoute(), test::KernelRouteName);

// By hand: scale 0.5, ties to even, saturation at both ends (also of values
// past the int32 range).
TEST_P(QuantizeMapLoop, HandComputed) {
  const torch::Tensor x =
      torch::tensor({0.25f, 0.75f, 1.25f, -0.25f, -0.75f, 63.4f, 70.0f, -70.0f, 3e9f, -3e9f}).view({1, 10, 1, 1});
  const torch::Tensor q = nn::QuantizeMap(x, 0.5f, GetParam());
  EXPECT_EQ(q.scalar_type(), torch::kQInt8);
  EXPECT_FLOAT_EQ(q.q_scale(), 0.5);
  EXPECT_EQ(q.q_zero_point(), 0);
  // 0.5 -> 0, 1.5 -> 2, 2.5 -> 2, -0.5 -> 0, -1.5 -> -2, 126.8 -> 127, 140 -> 127, -140 -> -128
  EXPECT_TRUE(q.int_repr().flatten().equal(torch::tensor({0, 2, 2, 0, -2, 127, 127, -128, 127, -128}, torch::kChar)));
}

// Against libtorch's quantize_per_tensor, float32 and bfloat16 maps of many
// values (several parallel chunks), channels-last in and out.
TEST_P(QuantizeMapLoop, EqualsLibtorchsQuantization) {
  torch::manual_seed(21);
  const torch::Tensor x = (torch::randn({1, 3, 181, 243}) * 2).contiguous(at::MemoryFormat::ChannelsLast);
  for (const torch::ScalarType type : {torch::kFloat, torch::kBFloat16}) {
    const torch::Tensor input = x.to(type);
    const torch::Tensor q = nn::QuantizeMap(input, 0.021f, GetParam());
    EXPECT_TRUE(q.is_contiguous(at::MemoryFormat::ChannelsLast));
    const torch::Tensor expected = torch::quantize_per_tensor(input.to(torch::kFloat), 0.021, 0, torch::kQInt8);
    const torch::Tensor difference = q.int_repr().to(torch::kInt) - expected.int_repr().to(torch::kInt);
    // Ties may round apart (x * (1 / scale) against x / scale), by one step.
    EXPECT_LE(difference.abs().max().item<int>(), 1) << c10::toString(type);
    EXPECT_LT(difference.ne(0).sum().item<int>(), 10) << c10::toString(type);
  }
}

}  // namespace
}  // namespace agronav

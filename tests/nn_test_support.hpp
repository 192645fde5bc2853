// Test helpers for the libtorch networks (segmentation and lines).
#pragma once

#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/kernel_route.hpp"
#include "nn/layers.hpp"

namespace agronav::test {

// A kernel test on every route, instantiated with
//   INSTANTIATE_TEST_SUITE_P(Seg, Name, test::EveryKernelRoute(), test::KernelRouteName);
// a route this CPU cannot run is skipped with the reason.
class KernelRouteTest : public ::testing::TestWithParam<nn::KernelRoute> {
 protected:
  void SetUp() override {
    std::string why_not;
    if (!nn::CanRun(GetParam(), &why_not)) GTEST_SKIP() << "the " << nn::ToString(GetParam()) << " route: " << why_not;
  }
};

inline auto EveryKernelRoute() { return ::testing::ValuesIn(nn::AllKernelRoutes()); }

inline std::string KernelRouteName(const ::testing::TestParamInfo<nn::KernelRoute>& info) {
  return nn::ToString(info.param);
}

// Two copies of one network, built by `make` (same seed), their BatchNorm
// statistics moved away from (0, 1) by a few training passes on inputs of
// `warm_size`, one prepared for inference in each precision. Returns the
// relative L2 distance of the bf16 copy's output on `x` from the fp32 one's;
// checks that the bf16 copy's weights really are bfloat16.
template <class Network>
double BFloat16RelativeError(const std::function<Network()>& make, int warm_size, const torch::Tensor& x) {
  auto prepared = [&](Precision precision) {
    torch::manual_seed(3);
    Network net = make();
    net->train();
    {
      torch::NoGradGuard no_grad;
      for (int i = 0; i < 2; ++i) net->forward(torch::randn({2, 3, warm_size, warm_size}) * 2 + 0.5);
    }
    nn::PrepareForInference(*net, true, true, precision);
    return net;
  };
  Network fp32 = prepared(Precision::kFloat32), bf16 = prepared(Precision::kBFloat16);
  EXPECT_EQ(nn::WeightType(*bf16), torch::kBFloat16);
  torch::InferenceMode inference;
  const torch::Tensor input = x.contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor reference = fp32->forward(input);
  const torch::Tensor low = bf16->forward(input.to(torch::kBFloat16));
  return (low.to(torch::kFloat) - reference).norm().item<double>() / reference.norm().item<double>();
}

// A tensor as raw float32 (C order), for the Python references to read.
inline void WriteRawFloats(const torch::Tensor& t, const std::string& path) {
  const torch::Tensor c = t.to(torch::kFloat).contiguous();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(c.data_ptr<float>()), static_cast<std::streamsize>(c.numel() * sizeof(float)));
  ASSERT_TRUE(out.good()) << path;
}

}  // namespace agronav::test

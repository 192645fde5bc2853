#include "nn/kernels/clamp_in_place.hpp"

#include <limits>

#include <gtest/gtest.h>

namespace agronav {
namespace {

// Bit for bit what libtorch's clamp gives, for both types, dense layouts of
// either kind and a strided view (which takes libtorch's path).
TEST(ClampInPlace, EqualsTorchClampExactly) {
  torch::manual_seed(5);
  const float inf = std::numeric_limits<float>::infinity();
  for (const auto type : {torch::kFloat, torch::kBFloat16})
    for (const auto& [lo, hi] : {std::pair<float, float>{0.0f, 6.0f}, {0.0f, inf}})
      for (int layout = 0; layout < 3; ++layout) {
        torch::Tensor x = (torch::randn({2, 24, 37, 53}) * 8).to(type);
        if (layout == 1) x = x.contiguous(at::MemoryFormat::ChannelsLast);
        if (layout == 2) x = x.slice(3, 1, 40, 2);  // not dense
        const torch::Tensor expected = torch::clamp(x, lo, hi);
        nn::ClampInPlace(x, lo, hi);
        EXPECT_TRUE(torch::equal(x, expected)) << type << " layout " << layout << " hi " << hi;
        EXPECT_GT((x == 0).sum().item<int64_t>(), 0);  // the cases clamp something
      }
}

}  // namespace
}  // namespace agronav

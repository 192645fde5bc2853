#include "nn/kernels/add_resized.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "nn_test_support.hpp"

namespace agronav {
namespace {

torch::Tensor Resized(const torch::Tensor& x, int64_t h, int64_t w) {
  namespace F = torch::nn::functional;
  return F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kBilinear).align_corners(false));
}

// Every route the CPU can run (test::KernelRouteTest).
class AddResizedLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, AddResizedLoop, test::EveryKernelRoute(), test::KernelRouteName);

struct Shape {
  int64_t h, w, coarse_h, coarse_w;
};

// Exact doubling, the odd sizes of frames that do not halve evenly, a
// shrink, equal sizes, and the head's 1x2 image-pooling map onto 45x80.
const Shape kShapes[] = {{36, 44, 18, 22}, {35, 45, 18, 23}, {9, 12, 18, 23}, {7, 5, 7, 5}, {45, 80, 1, 2}};

using InPlace = std::function<void(torch::Tensor& y, const torch::Tensor& coarse)>;
using Reference = std::function<torch::Tensor(const torch::Tensor& y, const torch::Tensor& resized)>;

// `run` against `reference` on y and the resized coarse map, in float32 and
// (where `bfloat16`) in bfloat16: the float32 result rounded once, to within
// one unit in the last place plus the float32 tolerance (where y and the
// resized value cancel, float32 differences of 1e-6 can round either way).
void ExpectInPlaceIsReference(const torch::Tensor& y, const torch::Tensor& coarse, const InPlace& run,
                              const Reference& reference, bool bfloat16, const std::string& what) {
  const auto cl = at::MemoryFormat::ChannelsLast;
  torch::Tensor out = y.clone();
  run(out, coarse);
  EXPECT_TRUE(out.is_contiguous(cl));
  EXPECT_LT((out - reference(y, Resized(coarse, y.size(2), y.size(3)))).abs().max().item<float>(), 1e-5f) << what;
  if (!bfloat16) return;
  const torch::Tensor yb = y.to(torch::kBFloat16), coarse_b = coarse.to(torch::kBFloat16);
  const torch::Tensor expected_b =
      reference(yb.to(torch::kFloat), Resized(coarse_b.to(torch::kFloat), y.size(2), y.size(3)))
          .to(torch::kBFloat16)
          .to(torch::kFloat);
  torch::Tensor out_b = yb.clone();
  run(out_b, coarse_b);
  EXPECT_EQ(out_b.scalar_type(), torch::kBFloat16);
  const torch::Tensor error = (out_b.to(torch::kFloat) - expected_b).abs();
  EXPECT_TRUE((error <= expected_b.abs() / 128 + 1e-5).all().item<bool>()) << what;
}

// Against libtorch's resize and add, with channel counts that are not a
// multiple of the vector width.
TEST_P(AddResizedLoop, IsTorchResizeThenAdd) {
  torch::manual_seed(8);
  const auto cl = at::MemoryFormat::ChannelsLast;
  for (const Shape& k : kShapes) {
    for (const int64_t channels : {21, 40}) {  // under one vector of bfloat16, and one and a part
      // ReLU runs in the same pass, hardswish after it.
      for (const nn::Activation act : {nn::Activation::kNone, nn::Activation::kReLU, nn::Activation::kHardSwish}) {
        const std::string what = std::to_string(k.h) + "x" + std::to_string(k.w) + " act " +
                                 std::to_string(static_cast<int>(act)) + " channels " + std::to_string(channels);
        const torch::Tensor y = torch::randn({2, channels, k.h, k.w}).contiguous(cl);
        const torch::Tensor coarse = torch::randn({2, channels, k.coarse_h, k.coarse_w}).contiguous(cl);
        // bfloat16 with hardswish: rounded twice, nothing new to check.
        ExpectInPlaceIsReference(
            y, coarse, [&](torch::Tensor& out, const torch::Tensor& c) { nn::AddResizedInPlace(out, c, act, GetParam()); },
            [&](const torch::Tensor& a, const torch::Tensor& resized) { return nn::Activate(a + resized, act); },
            act != nn::Activation::kHardSwish, what);
      }
    }
  }
}

// The multiplying twin, also with the head's 128 channels.
TEST_P(AddResizedLoop, MultiplyIsTorchResizeThenMultiply) {
  torch::manual_seed(10);
  const auto cl = at::MemoryFormat::ChannelsLast;
  for (const Shape& k : kShapes) {
    for (const int64_t channels : {21, 40, 128}) {
      const std::string what = std::to_string(k.h) + "x" + std::to_string(k.w) + " channels " + std::to_string(channels);
      const torch::Tensor y = torch::randn({1, channels, k.h, k.w}).contiguous(cl);
      const torch::Tensor coarse = torch::randn({1, channels, k.coarse_h, k.coarse_w}).contiguous(cl);
      ExpectInPlaceIsReference(
          y, coarse, [&](torch::Tensor& out, const torch::Tensor& c) { nn::MultiplyResizedInPlace(out, c, GetParam()); },
          [](const torch::Tensor& a, const torch::Tensor& resized) { return a * resized; }, true, what);
    }
  }
}

// NCHW maps go through libtorch.
TEST(AddResizedInPlace, PlanarMapsTakeLibtorchsPath) {
  torch::manual_seed(9);
  const torch::Tensor y = torch::randn({1, 3, 10, 12}), coarse = torch::randn({1, 3, 5, 6});
  torch::Tensor out = y.clone();
  nn::AddResizedInPlace(out, coarse, nn::Activation::kReLU);
  EXPECT_TRUE(torch::allclose(out, torch::relu(y + Resized(coarse, 10, 12))));
  torch::Tensor product = y.clone();
  nn::MultiplyResizedInPlace(product, coarse);
  EXPECT_TRUE(torch::allclose(product, y * Resized(coarse, 10, 12)));
}

}  // namespace
}  // namespace agronav

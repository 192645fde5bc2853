#include "nn/kernels/argmax_of_resized.hpp"

#include <gtest/gtest.h>

#include "nn/layers.hpp"
#include "nn_test_support.hpp"

namespace agronav {
namespace {

using Sizes = std::vector<std::array<int64_t, 2>>;

// libtorch's way: every resize made, then argmax.
torch::Tensor ResizeThenArgmax(torch::Tensor logits, const Sizes& sizes, torch::Tensor* resized) {
  logits = logits.to(torch::kFloat);
  for (const auto& [h, w] : sizes) logits = nn::Resize(logits, {h, w});
  *resized = logits;
  return logits.argmax(1).to(torch::kUInt8);
}

// Labels agree with libtorch's except at near-ties: where they differ, the
// two classes' resized logits are within float32 rounding of each other.
void ExpectSameLabels(const torch::Tensor& logits, const Sizes& sizes, const std::string& what, nn::KernelRoute route) {
  torch::Tensor resized;
  const torch::Tensor expected = ResizeThenArgmax(logits, sizes, &resized);
  const torch::Tensor labels = nn::ArgmaxOfResized(logits, sizes, route);
  ASSERT_EQ(labels.sizes(), expected.sizes()) << what;
  ASSERT_EQ(labels.scalar_type(), torch::kUInt8) << what;
  const torch::Tensor differ = labels.ne(expected);
  const int64_t n_differ = differ.sum().item<int64_t>();
  EXPECT_LE(n_differ, std::max<int64_t>(1, labels.numel() / 1000)) << what;
  if (n_differ == 0) return;
  const torch::Tensor ours = resized.gather(1, labels.to(torch::kLong).unsqueeze(1)).squeeze(1);
  const torch::Tensor theirs = resized.gather(1, expected.to(torch::kLong).unsqueeze(1)).squeeze(1);
  const torch::Tensor gap = (ours - theirs).abs().masked_select(differ);
  EXPECT_LT(gap.max().item<float>(), 1e-5f) << what;
}

// Every route the CPU can run (test::KernelRouteTest).
class ArgmaxOfResizedLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, ArgmaxOfResizedLoop, test::EveryKernelRoute(), test::KernelRouteName);

// Worked by hand: channel 0 is [0, 4], channel 1 is [2, 2]; doubled, the
// centres of the four output pixels map back to -0.25 (clamped to 0), 0.25,
// 0.75 and 1.25 (the border), so channel 0 becomes 0, 1, 3, 4.
TEST_P(ArgmaxOfResizedLoop, HandComputedDoubling) {
  const torch::Tensor logits = torch::tensor({0.0f, 4.0f, 2.0f, 2.0f}).view({1, 2, 1, 2});
  const torch::Tensor labels = nn::ArgmaxOfResized(logits, {{1, 4}}, GetParam());
  ASSERT_EQ(labels.sizes(), (std::vector<int64_t>{1, 1, 4}));
  EXPECT_TRUE(labels.flatten().equal(torch::tensor({1, 1, 0, 0}, torch::kUInt8)));
  // Equal values: the first class, as argmax.
  EXPECT_TRUE(nn::ArgmaxOfResized(torch::ones({1, 3, 2, 2}), {{4, 4}}, GetParam()).eq(0).all().item<bool>());
}

// Against libtorch: exact doubling, the odd sizes of frames that do not
// halve evenly, a shrink (sources of 16 outputs wider than 16 samples: the
// AVX-512 loop's gathers), no resize at all, one class and more classes than
// a vector holds, float32 and bfloat16, planar and channels-last. Each case
// runs three times in a row and the cases in turn: the taps kept for the
// last chain are reused, then replaced.
TEST_P(ArgmaxOfResizedLoop, IsResizeThenArgmax) {
  torch::manual_seed(11);
  struct Case {
    int64_t classes, h, w;
    Sizes sizes;
  };
  const std::vector<Case> cases = {
      {8, 18, 32, {{36, 64}}},         {8, 23, 40, {{45, 80}}},  {19, 9, 11, {{35, 43}}},
      {3, 30, 40, {{12, 17}}},         {5, 12, 16, {{12, 16}}},  {1, 6, 7, {{13, 14}}},
      {8, 18, 32, {{36, 64}, {72, 128}}}, {8, 18, 32, {{36, 64}, {50, 90}}}, {4, 10, 10, {{20, 20}, {7, 31}}},
  };
  for (const Case& k : cases) {
    const std::string what = std::to_string(k.classes) + " classes " + std::to_string(k.h) + "x" + std::to_string(k.w) +
                             " to " + std::to_string(k.sizes.back()[0]) + "x" + std::to_string(k.sizes.back()[1]) +
                             " in " + std::to_string(k.sizes.size()) + " resizes";
    const torch::Tensor logits = torch::randn({2, k.classes, k.h, k.w}) * 3;
    ExpectSameLabels(logits, k.sizes, what, GetParam());
    ExpectSameLabels(logits.contiguous(at::MemoryFormat::ChannelsLast), k.sizes, what + " channels-last", GetParam());
    ExpectSameLabels(logits.to(torch::kBFloat16), k.sizes, what + " bfloat16", GetParam());
  }
}

// The two resizes of the segmenter's chain differ from one resize straight
// to the last size: the chain is reproduced, not shortened.
TEST(ArgmaxOfResized, ChainIsNotOneResize) {
  torch::manual_seed(12);
  const torch::Tensor logits = torch::randn({1, 8, 18, 32}) * 3;
  const Sizes chain = {{36, 64}, {50, 90}};
  const torch::Tensor labels = nn::ArgmaxOfResized(logits, chain);
  torch::Tensor resized;
  const torch::Tensor direct = ResizeThenArgmax(logits, {{50, 90}}, &resized);
  EXPECT_GT(labels.ne(direct).sum().item<int64_t>(), 0);
}

TEST(ArgmaxOfResized, RejectsBadShapes) {
  EXPECT_THROW(nn::ArgmaxOfResized(torch::zeros({1, 256, 2, 2}), {{4, 4}}), c10::Error);
  EXPECT_THROW(nn::ArgmaxOfResized(torch::zeros({2, 2, 2}), {{4, 4}}), c10::Error);
  EXPECT_THROW(nn::ArgmaxOfResized(torch::zeros({1, 2, 2, 2}), {{0, 4}}), c10::Error);
}

}  // namespace
}  // namespace agronav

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

// Labels agree with the reference's except at near-ties: where they differ,
// the two classes' values (`values`: the reference's, [N, K, H, W]) are
// within float32 rounding of each other.
void ExpectAgreeButForTies(const torch::Tensor& labels, const torch::Tensor& expected, const torch::Tensor& values,
                           const std::string& what) {
  ASSERT_EQ(labels.sizes(), expected.sizes()) << what;
  ASSERT_EQ(labels.scalar_type(), torch::kUInt8) << what;
  const torch::Tensor differ = labels.ne(expected);
  const int64_t n_differ = differ.sum().item<int64_t>();
  EXPECT_LE(n_differ, std::max<int64_t>(1, labels.numel() / 1000)) << what;
  if (n_differ == 0) return;
  const torch::Tensor ours = values.gather(1, labels.to(torch::kLong).unsqueeze(1)).squeeze(1);
  const torch::Tensor theirs = values.gather(1, expected.to(torch::kLong).unsqueeze(1)).squeeze(1);
  const torch::Tensor gap = (ours - theirs).abs().masked_select(differ);
  EXPECT_LT(gap.max().item<float>(), 1e-5f) << what;
}

void ExpectSameLabels(const torch::Tensor& logits, const Sizes& sizes, const std::string& what, nn::KernelRoute route) {
  torch::Tensor resized;
  const torch::Tensor expected = ResizeThenArgmax(logits, sizes, &resized);
  ExpectAgreeButForTies(nn::ArgmaxOfResized(logits, sizes, route), expected, resized, what);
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


// The linear colour models' reference: every plane resized by libtorch, each
// model evaluated with the pixel's colour, then the argmax over a zero (the
// reference class) and the models' values. `values` gets them, [N, 1 + M, H, W].
torch::Tensor ResizeThenEvaluate(const torch::Tensor& models, const torch::Tensor& colour, const Sizes& sizes,
                                 torch::Tensor* values) {
  torch::Tensor planes = models.to(torch::kFloat);
  for (const auto& [h, w] : sizes) planes = nn::Resize(planes, {h, w});
  const torch::Tensor c = colour.to(torch::kFloat).permute({0, 3, 1, 2}) / 255;  // [N, 3, H, W]
  std::vector<torch::Tensor> d = {torch::zeros_like(c.slice(1, 0, 1))};
  for (int64_t m = 0; m < planes.size(1) / 4; ++m) {
    const torch::Tensor a = planes.slice(1, 4 * m, 4 * m + 3), b = planes.slice(1, 4 * m + 3, 4 * m + 4);
    d.push_back((a * c).sum(1, true) + b);
  }
  *values = torch::cat(d, 1);
  return values->argmax(1).to(torch::kUInt8);
}

class ArgmaxOfResizedLinearModelsLoop : public test::KernelRouteTest {};
INSTANTIATE_TEST_SUITE_P(Seg, ArgmaxOfResizedLinearModelsLoop, test::EveryKernelRoute(), test::KernelRouteName);

// By hand, no resize: model 1 is "first channel above one half", model 2
// "third channel above 0.2, by more than model 1": colours 0, 100, 128 and
// 255 in the first channel, 0 or 255 in the third.
TEST_P(ArgmaxOfResizedLinearModelsLoop, HandComputedModels) {
  torch::Tensor models = torch::zeros({1, 8, 1, 4});
  models[0][0].fill_(1.0f), models[0][3].fill_(-0.5f);  // d1 = c0 - 0.5
  models[0][6].fill_(1.0f), models[0][7].fill_(-0.2f);  // d2 = c2 - 0.2
  torch::Tensor colour = torch::zeros({1, 1, 4, 3}, torch::kUInt8);
  const std::vector<int> first = {0, 100, 128, 255};
  for (int x = 0; x < 4; ++x) colour[0][0][x][0] = first[static_cast<size_t>(x)];
  const torch::Tensor none = nn::ArgmaxOfResizedLinearModels(models, colour, {{1, 4}}, GetParam());
  EXPECT_TRUE(none.flatten().equal(torch::tensor({0, 0, 1, 1}, torch::kUInt8)));
  colour.select(3, 2).fill_(255);  // d2 = 0.8: above d1 = 0.5 for colour 255, and above all else
  const torch::Tensor third = nn::ArgmaxOfResizedLinearModels(models, colour, {{1, 4}}, GetParam());
  EXPECT_TRUE(third.flatten().equal(torch::tensor({2, 2, 2, 2}, torch::kUInt8)));
}

// Against libtorch's resize and the models written out: one to three models,
// a doubling, odd frame sizes, a shrink, a chain of two resizes, planar and
// channels-last models; colours at random.
TEST_P(ArgmaxOfResizedLinearModelsLoop, IsResizeThenEvaluate) {
  torch::manual_seed(13);
  struct Case {
    int64_t models, h, w;
    Sizes sizes;
  };
  const std::vector<Case> cases = {
      {1, 16, 16, {{32, 32}}}, {2, 20, 20, {{37, 61}}}, {3, 30, 40, {{12, 17}}}, {1, 9, 11, {{20, 20}, {35, 43}}},
  };
  for (const Case& k : cases) {
    const std::string what = std::to_string(k.models) + " models " + std::to_string(k.h) + "x" +
                             std::to_string(k.w) + " to " + std::to_string(k.sizes.back()[0]) + "x" +
                             std::to_string(k.sizes.back()[1]);
    const torch::Tensor models = torch::randn({2, 4 * k.models, k.h, k.w});
    const torch::Tensor colour =
        torch::randint(0, 256, {2, k.sizes.back()[0], k.sizes.back()[1], 3}, torch::kLong).to(torch::kUInt8);
    for (const torch::Tensor& m : {models, models.contiguous(at::MemoryFormat::ChannelsLast)}) {
      torch::Tensor values;
      const torch::Tensor expected = ResizeThenEvaluate(m, colour, k.sizes, &values);
      ExpectAgreeButForTies(nn::ArgmaxOfResizedLinearModels(m, colour, k.sizes, GetParam()), expected, values, what);
    }
  }
}

TEST(ArgmaxOfResizedLinearModels, RejectsBadShapes) {
  const torch::Tensor colour = torch::zeros({1, 4, 4, 3}, torch::kUInt8);
  EXPECT_THROW(nn::ArgmaxOfResizedLinearModels(torch::zeros({1, 6, 2, 2}), colour, {{4, 4}}), c10::Error);
  EXPECT_THROW(nn::ArgmaxOfResizedLinearModels(torch::zeros({1, 4, 2, 2}), colour, {{4, 5}}), c10::Error);
  EXPECT_THROW(nn::ArgmaxOfResizedLinearModels(torch::zeros({1, 4, 2, 2}), colour.to(torch::kFloat), {{4, 4}}),
               c10::Error);
  EXPECT_THROW(nn::ArgmaxOfResizedLinearModels(torch::zeros({1, 4, 2, 2}), colour, {}), c10::Error);
}

}  // namespace
}  // namespace agronav

#include "tools/train/weight_average.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace agronav {
namespace {

TEST(WeightAverage, DecayRampsUpToItsValue) {
  EXPECT_DOUBLE_EQ(WeightAverage::DecayAt(0.998, 0), 0.1);
  EXPECT_DOUBLE_EQ(WeightAverage::DecayAt(0.998, 10), 11.0 / 20.0);
  EXPECT_DOUBLE_EQ(WeightAverage::DecayAt(0.998, 100000), 0.998);
}

TEST(WeightAverage, AveragesParametersAndCopiesBuffers) {
  torch::nn::BatchNorm1d source(2), average(2);
  torch::NoGradGuard no_grad;
  source->weight.fill_(4.0);
  source->running_mean.fill_(7.0);
  WeightAverage ema(*source, *average, 0.5);
  EXPECT_TRUE(torch::allclose(average->weight, torch::full({2}, 4.0)));  // starts as the copy

  source->weight.fill_(8.0);
  source->running_mean.fill_(-3.0);
  ema.Update(100);  // decay min(0.5, 101/110) = 0.5: 0.5 * 4 + 0.5 * 8
  EXPECT_TRUE(torch::allclose(average->weight, torch::full({2}, 6.0)));
  EXPECT_TRUE(torch::allclose(average->running_mean, torch::full({2}, -3.0)));
  ema.Update(0);  // decay 0.1: 0.1 * 6 + 0.9 * 8
  EXPECT_TRUE(torch::allclose(average->weight, torch::full({2}, 7.8)));
  EXPECT_TRUE(torch::allclose(source->weight, torch::full({2}, 8.0)));  // the source is untouched
}

}  // namespace
}  // namespace agronav

// Channel dropout that draws a sample's mask whichever process holds it.
#include "nn/sharded_dropout.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

// One process draws what libtorch's Dropout2d draws from the same seed.
TEST(ShardedDropout2d, OneProcessDrawsWhatDropout2dDraws) {
  const torch::Tensor x = torch::rand({4, 16, 5, 6}).contiguous(at::MemoryFormat::ChannelsLast) + 0.5;
  torch::nn::Dropout2d reference(0.3);
  nn::ShardedDropout2d sharded(0.3);
  torch::manual_seed(21);
  const torch::Tensor want = reference->forward(x);
  torch::manual_seed(21);
  const torch::Tensor got = sharded->forward(x);
  EXPECT_TRUE(torch::equal(got, want));
  const double dropped = (want == 0).to(torch::kDouble).mean().item<double>();
  EXPECT_GT(dropped, 0.1);  // channels were dropped
  EXPECT_LT(dropped, 0.6);
  sharded->eval();
  EXPECT_TRUE(torch::equal(sharded->forward(x), x));
}

// A process holding samples 2 and 3 of a batch of 4 gets their rows of the
// whole batch's mask.
TEST(ShardedDropout2d, AShardGetsItsRowsOfTheBatchsMask) {
  const torch::Tensor x = torch::rand({4, 16, 3, 3}) + 0.5;
  nn::ShardedDropout2d dropout(0.5);
  torch::manual_seed(22);
  const torch::Tensor whole = dropout->forward(x);
  nn::BatchShardScope shard({2, 2, 4});
  torch::manual_seed(22);
  const torch::Tensor part = dropout->forward(x.narrow(0, 2, 2));
  EXPECT_TRUE(torch::equal(part, whole.narrow(0, 2, 2)));
  EXPECT_THROW(dropout->forward(x), c10::Error);  // a shard of 2, not 4
}

}  // namespace
}  // namespace agronav

// Internal: channel dropout (libtorch's Dropout2d) that draws the same mask
// for a sample whichever process of a data-parallel training holds it: the
// mask of the whole batch is drawn, and a process that holds the samples
// [first, first + count) of it takes those rows. One process draws exactly
// what Dropout2d draws.
#pragma once

#include <cstdint>

#include <torch/torch.h>

namespace agronav::nn {

// The samples of the batch this process trains on (process-wide while it
// lives; the training loop makes it for a data-parallel run).
struct BatchShardRows {
  int64_t first = 0, count = 0, batch = 0;
};

class BatchShardScope {
 public:
  explicit BatchShardScope(const BatchShardRows& rows);
  ~BatchShardScope();
  BatchShardScope(const BatchShardScope&) = delete;
  BatchShardScope& operator=(const BatchShardScope&) = delete;
};

class ShardedDropout2dImpl : public torch::nn::Module {
 public:
  explicit ShardedDropout2dImpl(double p) : p_(p) {}
  torch::Tensor forward(const torch::Tensor& x);

 private:
  double p_;
};
TORCH_MODULE(ShardedDropout2d);

}  // namespace agronav::nn

// Internal: BatchNorm whose batch statistics span every process of a
// data-parallel training (the trainers' documented choice): each process
// holds a shard of the batch, and the mean and variance, and in the
// backward pass the sums the input gradient needs, are summed over all
// shards, so that the forward and backward passes equal one process's over
// the whole batch. ConvNormAct uses it while a BatchNormSynchronization
// lives and the layer trains; otherwise libtorch's batch norm runs.
#pragma once

#include <functional>

#include <torch/torch.h>

namespace agronav::nn {

// Sums a float64 CPU tensor in place over the data-parallel group (an
// all-reduce); every process calls it in the same order.
using GroupSum = std::function<void(torch::Tensor&)>;

// Process-wide while it lives (one at a time; the training loop makes it).
class BatchNormSynchronization {
 public:
  explicit BatchNormSynchronization(GroupSum sum);
  ~BatchNormSynchronization();
  BatchNormSynchronization(const BatchNormSynchronization&) = delete;
  BatchNormSynchronization& operator=(const BatchNormSynchronization&) = delete;
};

// Whether one lives.
bool BatchNormSynchronized();

// Training-mode batch norm of x [N, C, H, W] over the group's batch, with
// bn's affine parameters; updates bn's running statistics as libtorch does
// (momentum, unbiased variance). Only while BatchNormSynchronized().
torch::Tensor SynchronizedBatchNorm(const torch::Tensor& x, torch::nn::BatchNorm2dImpl& bn);

}  // namespace agronav::nn

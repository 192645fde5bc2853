// Internal: the process group of a data-parallel training (training.hpp's
// DataParallel) as the trainers use it: each rank's shard of a batch, the
// loss of the whole batch from the shards' sums, the gradients summed over
// the group, rank 0's training state on every rank. With a world of one
// every call is the single-process computation and nothing is opened.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "agronav/tools/training.hpp"

namespace agronav {

// The samples [first, first + count) of a batch.
struct BatchShard {
  int first = 0;
  int count = 0;
};

// A part of a loss: `sum` over the shard's samples (a scalar with its
// graph), divided by the batch's `count` (pixels, weights: how many the sum
// would be averaged over), times `weight`.
struct LossTerm {
  torch::Tensor sum;
  double count = 0;  // the shard's
  double weight = 1;
};

// The term of a class-weighted cross-entropy over labels with `ignore`
// (libtorch's, summed): its count is the weight of the labelled pixels
// (their number where class_weights is undefined).
LossTerm CrossEntropyTerm(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& class_weights,
                          int64_t ignore, double weight = 1);

class DataParallelGroup {
 public:
  // Joins the group: waits until all world_size ranks are there (timeout_s).
  // Throws ConfigError for options out of range, Error when the group
  // cannot be formed.
  explicit DataParallelGroup(const DataParallel& options);
  ~DataParallelGroup();
  DataParallelGroup(const DataParallelGroup&) = delete;
  DataParallelGroup& operator=(const DataParallelGroup&) = delete;

  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }
  bool leader() const { return options_.rank == 0; }
  bool distributed() const { return options_.world_size > 1; }

  // This rank's shard of a batch of `batch_size` (which the world size must
  // divide: ConfigError otherwise).
  BatchShard ShardOf(int batch_size) const;

  // t summed over the group, in place (a CPU tensor).
  void Sum(torch::Tensor& t) const;
  double Sum(double value) const;

  // The whole batch's loss as this rank's part of it: sum over terms of
  // weight * sum / (the group's count); the parts of all ranks add up to it,
  // and so do their gradients once summed (SumGradients). A term with no
  // count over the group adds nothing; undefined when no term has one.
  torch::Tensor Loss(const std::vector<LossTerm>& terms) const;

  // Every parameter's gradient summed over the group (in buckets of a few
  // MB; a parameter without a gradient counts as zeros).
  void SumGradients(const std::vector<torch::Tensor>& parameters) const;

  // Rank 0's bytes on every rank.
  std::string Broadcast(const std::string& bytes) const;

 private:
  // Runs a collective, its errors as agronav Errors naming the group.
  template <class Collective>
  void Run(const char* what, const Collective& collective) const;

  struct Connection;  // the store and the Gloo process group
  DataParallel options_;
  std::unique_ptr<Connection> connection_;
};

}  // namespace agronav

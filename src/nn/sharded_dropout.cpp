#include "nn/sharded_dropout.hpp"

#include <cassert>
#include <optional>

namespace agronav::nn {
namespace {

std::optional<BatchShardRows> active_rows;

}  // namespace

BatchShardScope::BatchShardScope(const BatchShardRows& rows) {
  assert(!active_rows && rows.first >= 0 && rows.first + rows.count <= rows.batch);
  active_rows = rows;
}

BatchShardScope::~BatchShardScope() { active_rows.reset(); }

torch::Tensor ShardedDropout2dImpl::forward(const torch::Tensor& x) {
  if (!is_training() || p_ == 0) return x;
  const BatchShardRows rows = active_rows.value_or(BatchShardRows{0, x.size(0), x.size(0)});
  TORCH_CHECK(x.size(0) == rows.count, "ShardedDropout2d: a batch of ", x.size(0), " samples, the shard has ",
              rows.count);
  // As libtorch's feature dropout draws it: a [N, C, 1, 1] Bernoulli mask
  // scaled by 1 / (1 - p), N the whole batch's samples.
  torch::Tensor noise = torch::empty({rows.batch, x.size(1), 1, 1}, x.options());
  noise.bernoulli_(1 - p_).div_(1 - p_);
  return x * noise.narrow(0, rows.first, rows.count);
}

}  // namespace agronav::nn

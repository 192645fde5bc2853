// Batch norm over the shards of a data-parallel batch.
#include "nn/synchronized_batch_norm.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

namespace agronav {
namespace {

double MaxDifference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a.to(torch::kDouble) - b.to(torch::kDouble)).abs().max().item<double>();
}

// An all-reduce between two threads: each call waits for the other
// thread's call of the same turn and both leave with the sum.
class TwoThreadSum {
 public:
  void operator()(torch::Tensor& t) {
    std::unique_lock<std::mutex> lock(mutex_);
    const long long turn = turn_;
    if (arrived_ == 0) {
      sum_ = t.clone();
      arrived_ = 1;
      done_.wait(lock, [&] { return turn_ != turn; });
      t.copy_(result_);
    } else {
      result_ = sum_ + t;
      t.copy_(result_);
      arrived_ = 0;
      ++turn_;
      done_.notify_all();
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  torch::Tensor sum_, result_;
  int arrived_ = 0;
  long long turn_ = 0;
};

torch::nn::BatchNorm2d MakeNorm(int channels) {
  torch::nn::BatchNorm2d bn(torch::nn::BatchNorm2dOptions(channels).eps(1e-5));
  torch::NoGradGuard no_grad;
  bn->weight.copy_(torch::rand({channels}) + 0.5);
  bn->bias.copy_(torch::randn({channels}));
  bn->running_mean.copy_(torch::randn({channels}));
  bn->running_var.copy_(torch::rand({channels}) + 0.5);
  bn->train();
  return bn;
}

torch::nn::BatchNorm2d CopyOf(const torch::nn::BatchNorm2d& bn) {
  auto copy = std::dynamic_pointer_cast<torch::nn::BatchNorm2dImpl>(bn->clone());
  return torch::nn::BatchNorm2d(copy);
}

struct NormResult {
  torch::Tensor y, grad_x;
};

// y = bn(x) and the gradient of sum(y * upstream), by `norm`.
template <class Norm>
NormResult ForwardBackward(const torch::Tensor& x_in, const torch::Tensor& upstream, Norm norm) {
  torch::Tensor x = x_in.clone().requires_grad_(true);
  torch::Tensor y = norm(x);
  (y * upstream).sum().backward();
  return {y.detach(), x.grad()};
}

// One process: the same as libtorch's batch norm, forward, backward and
// running statistics, on a map far from zero mean.
TEST(SynchronizedBatchNorm, OneProcessIsLibtorchsBatchNorm) {
  torch::manual_seed(5);
  const torch::Tensor x = (torch::randn({4, 6, 5, 7}) * 3 + 40).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor upstream = torch::randn({4, 6, 5, 7});
  torch::nn::BatchNorm2d reference = MakeNorm(6), synchronized = CopyOf(reference);
  const NormResult want = ForwardBackward(x, upstream, [&](const torch::Tensor& v) { return reference->forward(v); });
  nn::BatchNormSynchronization sync([](torch::Tensor&) {});  // a group of one
  ASSERT_TRUE(nn::BatchNormSynchronized());
  const NormResult got =
      ForwardBackward(x, upstream, [&](const torch::Tensor& v) { return nn::SynchronizedBatchNorm(v, *synchronized); });
  EXPECT_LT(MaxDifference(got.y, want.y), 1e-4);
  EXPECT_LT(MaxDifference(got.grad_x, want.grad_x), 1e-4);
  EXPECT_LT(MaxDifference(synchronized->weight.grad(), reference->weight.grad()), 1e-3);
  EXPECT_LT(MaxDifference(synchronized->bias.grad(), reference->bias.grad()), 1e-4);
  EXPECT_LT(MaxDifference(synchronized->running_mean, reference->running_mean), 1e-4);
  EXPECT_LT(MaxDifference(synchronized->running_var, reference->running_var), 1e-4);
  EXPECT_EQ(synchronized->num_batches_tracked.item<int64_t>(), 1);
  EXPECT_GT(want.grad_x.abs().max().item<double>(), 1e-3);  // a gradient to compare
}

// Two shards of a batch on two threads, their statistics summed between
// them, give the whole batch's output and input gradient; their parameter
// gradients add up to the whole batch's, and both keep its running statistics.
TEST(SynchronizedBatchNorm, TwoShardsAreTheWholeBatch) {
  torch::manual_seed(6);
  const torch::Tensor x = torch::randn({4, 8, 6, 5}) * 2 - 3;
  const torch::Tensor upstream = torch::randn({4, 8, 6, 5});
  torch::nn::BatchNorm2d whole = MakeNorm(8);
  torch::nn::BatchNorm2d shard_norm[2] = {CopyOf(whole), CopyOf(whole)};
  const NormResult want = ForwardBackward(x, upstream, [&](const torch::Tensor& v) { return whole->forward(v); });

  TwoThreadSum sum;
  nn::BatchNormSynchronization sync([&](torch::Tensor& t) { sum(t); });
  NormResult shard[2];
  std::thread threads[2];
  for (int s = 0; s < 2; ++s)
    threads[s] = std::thread([&, s] {
      shard[s] = ForwardBackward(x.narrow(0, 2 * s, 2), upstream.narrow(0, 2 * s, 2), [&](const torch::Tensor& v) {
        return nn::SynchronizedBatchNorm(v, *shard_norm[s]);
      });
    });
  for (auto& t : threads) t.join();
  EXPECT_LT(MaxDifference(torch::cat({shard[0].y, shard[1].y}), want.y), 1e-5);
  EXPECT_LT(MaxDifference(torch::cat({shard[0].grad_x, shard[1].grad_x}), want.grad_x), 1e-5);
  EXPECT_LT(MaxDifference(shard_norm[0]->weight.grad() + shard_norm[1]->weight.grad(), whole->weight.grad()), 1e-4);
  EXPECT_LT(MaxDifference(shard_norm[0]->bias.grad() + shard_norm[1]->bias.grad(), whole->bias.grad()), 1e-4);
  for (const auto& n : shard_norm) {
    EXPECT_LT(MaxDifference(n->running_mean, whole->running_mean), 1e-6);
    EXPECT_LT(MaxDifference(n->running_var, whole->running_var), 1e-5);
  }
  // The shards alone would differ: their own statistics are not the batch's.
  torch::nn::BatchNorm2d alone = CopyOf(whole);
  const NormResult own = ForwardBackward(x.narrow(0, 0, 2), upstream.narrow(0, 0, 2),
                                         [&](const torch::Tensor& v) { return alone->forward(v); });
  EXPECT_GT(MaxDifference(own.y, want.y.narrow(0, 0, 2)), 1e-3);
}

}  // namespace
}  // namespace agronav

#include "nn/synchronized_batch_norm.hpp"

#include <cassert>
#include <memory>

namespace agronav::nn {
namespace {

std::unique_ptr<GroupSum> active_sum;

const std::vector<int64_t> kReduced{0, 2, 3};  // all but the channels

// The group's sum of a per-channel statistic, in float64 (every process
// gets the same values).
torch::Tensor GroupSumOf(const torch::Tensor& local) {
  assert(active_sum);
  torch::Tensor t = local.to(torch::kDouble).contiguous();
  (*active_sum)(t);
  return t;
}

torch::Tensor PerChannel(const torch::Tensor& v) { return v.view({1, -1, 1, 1}); }

// y = (x - mean) * inverse_std * weight + bias with the group's mean and
// inverse_std given (float64); the backward pass differentiates through
// them too (the group's sums of the gradient and of its product with the
// normalised map, accumulated in float64 as libtorch's CPU batch norm does).
class SynchronizedBatchNormFunction : public torch::autograd::Function<SynchronizedBatchNormFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const torch::Tensor& weight, const torch::Tensor& bias, const torch::Tensor& mean,
                               const torch::Tensor& inverse_std, double count) {
    const auto type = x.scalar_type();
    const torch::Tensor normalised = (x - PerChannel(mean.to(type))) * PerChannel(inverse_std.to(type));
    ctx->save_for_backward({normalised, weight, inverse_std});
    ctx->saved_data["count"] = count;
    return normalised * PerChannel(weight) + PerChannel(bias);
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &normalised = saved[0], &weight = saved[1], &inverse_std = saved[2];
    const torch::Tensor& grad = grad_outputs[0];
    const int64_t channels = grad.size(1);
    // This shard's parts of the parameters' gradients: the trainer sums
    // every parameter's gradient over the group afterwards.
    const torch::Tensor grad_bias = grad.sum(kReduced, false, torch::kDouble);
    const torch::Tensor grad_weight = (grad * normalised).sum(kReduced, false, torch::kDouble);
    const torch::Tensor sums = GroupSumOf(torch::cat({grad_bias, grad_weight}));
    const double count = ctx->saved_data["count"].toDouble();
    const auto type = grad.scalar_type();
    const torch::Tensor mean_grad = (sums.narrow(0, 0, channels) / count).to(type);
    const torch::Tensor mean_grad_normalised = (sums.narrow(0, channels, channels) / count).to(type);
    const torch::Tensor grad_input = (grad - PerChannel(mean_grad) - normalised * PerChannel(mean_grad_normalised)) *
                                     PerChannel((weight.to(torch::kDouble) * inverse_std).to(type));
    return {grad_input, grad_weight.to(weight.scalar_type()), grad_bias.to(weight.scalar_type()), torch::Tensor(),
            torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

BatchNormSynchronization::BatchNormSynchronization(GroupSum sum) {
  assert(!active_sum);
  active_sum = std::make_unique<GroupSum>(std::move(sum));
}

BatchNormSynchronization::~BatchNormSynchronization() { active_sum.reset(); }

bool BatchNormSynchronized() { return active_sum != nullptr; }

torch::Tensor SynchronizedBatchNorm(const torch::Tensor& x, torch::nn::BatchNorm2dImpl& bn) {
  TORCH_CHECK(bn.options.affine() && bn.options.track_running_stats(),
              "SynchronizedBatchNorm: an affine BatchNorm with running statistics");
  const int64_t channels = x.size(1);
  torch::Tensor mean, inverse_std;  // float64
  double count = 0;
  {
    // One exchange a layer: each shard's sums of x and of x^2, in float64,
    // where E[x^2] - E[x]^2 loses nothing that matters (a float32 x squared
    // is exact in float64).
    torch::NoGradGuard no_grad;
    const torch::Tensor wide = x.to(torch::kDouble);
    torch::Tensor sums = torch::empty({2 * channels + 1}, torch::kDouble);
    sums.narrow(0, 0, channels).copy_(wide.sum(kReduced));
    sums.narrow(0, channels, channels).copy_(wide.square().sum(kReduced));
    sums[2 * channels] = static_cast<double>(x.numel() / channels);
    sums = GroupSumOf(sums);
    count = sums[2 * channels].item<double>();
    mean = sums.narrow(0, 0, channels) / count;
    const torch::Tensor variance = (sums.narrow(0, channels, channels) / count - mean.square()).clamp_min(0);
    inverse_std = (variance + bn.options.eps()).rsqrt();
    // The running statistics as libtorch keeps them: momentum (a cumulative
    // average where it is none), the unbiased variance.
    bn.num_batches_tracked += 1;
    const double momentum = bn.options.momentum().has_value()
                                ? *bn.options.momentum()
                                : 1.0 / static_cast<double>(bn.num_batches_tracked.item<int64_t>());
    const torch::Tensor unbiased = variance * (count / std::max(count - 1, 1.0));
    bn.running_mean.mul_(1 - momentum).add_(mean.to(bn.running_mean.scalar_type()), momentum);
    bn.running_var.mul_(1 - momentum).add_(unbiased.to(bn.running_var.scalar_type()), momentum);
  }
  return SynchronizedBatchNormFunction::apply(x, bn.weight, bn.bias, mean, inverse_std, count);
}

}  // namespace agronav::nn

#include "models/seg/nn/lraspp.hpp"

#include <algorithm>
#include <cassert>

#include "nn/kernels/add_resized.hpp"
#include "nn/kernels/classified_up_step.hpp"
#include "nn/kernels/quantized_map.hpp"

namespace agronav::nn {

LRASPPHeadImpl::LRASPPHeadImpl(std::vector<int> in, std::vector<int> branch, int channels, int num_classes) {
  aspp_conv_ = register_module("aspp_conv", ConvNormAct(ConvNormActOptions{in[2], channels, 1, 1, 1, 1, true, false, Activation::kReLU}));
  pool_conv_ = register_module(
      "image_pool", ConvNormAct(ConvNormActOptions{in[2], channels, 1, 1, 1, 1, false, false, Activation::kSigmoid}));
  conv_up_input_ = register_module("conv_up_input", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, channels, 1)));
  for (size_t i = 0; i < branch.size(); ++i) {
    skip_convs_.push_back(register_module("convs" + std::to_string(i),
                                          torch::nn::Conv2d(torch::nn::Conv2dOptions(in[i], branch[i], 1).bias(false))));
    // The steps before the last write a map (RefinedUpStep): an int8 one
    // where calibrated. The last one's never exists (ClassifiedUpStep).
    conv_ups_.push_back(register_module(
        "conv_ups" + std::to_string(i),
        ConvNormAct(ConvNormActOptions{channels + branch[i], channels, 1, 1, 1, 1, true, false, Activation::kReLU,
                                       i > 0})));
  }
  dropout_ = register_module("dropout", ShardedDropout2d(0.1));
  classifier_ = register_module("conv_seg", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, num_classes, 1)));
  InitializeWeights(*this);
}

torch::Tensor LRASPPHeadImpl::forward(const std::vector<torch::Tensor>& features) {
  const torch::Tensor& deep = features.back();
  // The reference pools a fixed 49x49 window at stride (16, 20); a smaller
  // map pools all of it in that dimension (then it is global pooling there).
  const int64_t kh = std::min<int64_t>(49, deep.size(2)), kw = std::min<int64_t>(49, deep.size(3));
  // An int8 map pools in libtorch's int8 kernel (10x faster than its
  // dequantization), rounded to the map's scale.
  const torch::Tensor pooled =
      Values(torch::avg_pool2d(deep, {kh, kw}, {16, 20}), aspp_conv_->weight().scalar_type());
  torch::Tensor x = aspp_conv_->forward(deep);
  const torch::Tensor pool = pool_conv_->forward(pooled);
  if (fused_.empty()) {
    x = x * Resize(pool, {x.size(2), x.size(3)});
    return classifier_->forward(dropout_->forward(Refine(x, features)));
  }
  return ClassifyFused(MultiplyResizedInPlace(x, pool.to(x.scalar_type())), features);
}

torch::Tensor LRASPPHeadImpl::Refine(torch::Tensor x, const std::vector<torch::Tensor>& features) {
  x = conv_up_input_->forward(x);
  for (int i = static_cast<int>(skip_convs_.size()) - 1; i >= 0; --i) {
    const torch::Tensor& skip = features[i];
    x = Resize(x, {skip.size(2), skip.size(3)});
    x = torch::cat({x, skip_convs_[i]->forward(skip)}, 1);
    x = conv_ups_[i]->forward(x);
  }
  return x;
}

torch::Tensor LRASPPHeadImpl::ClassifyFused(torch::Tensor x, const std::vector<torch::Tensor>& features) {
  for (int i = static_cast<int>(fused_.size()) - 1;; --i) {
    FusedStep& step = fused_[i];
    const torch::Tensor coarse = step.on_coarse.Run(x, step.coarse_weight, step.coarse_bias, {}, Activation::kNone);
    // The last step (at 1/2) and the classifier in one pass, dropout passing
    // its input through at inference; the steps before it in one pass where
    // RefinedUpStep takes their maps.
    if (i == 0) return ClassifiedUpStep(features[0], step.skip_weight, coarse, classifier_weight_, classifier_bias_);
    ConvNormActImpl& up = *conv_ups_[i];
    if (RefinedUpStepTakes(features[i], coarse)) {
      x = RefinedUpStep(features[i], step.skip_weight, coarse,
                        up.int8_enabled() ? Int8Scale(up.ranges().output, true) : 0.0f);
    } else {
      torch::Tensor y = step.on_skip.Run(features[i], step.skip_weight, {}, {}, Activation::kNone);
      x = AddResizedInPlace(y, coarse, up.activation());
    }
    up.ObserveOutput(x);
  }
}

void LRASPPHeadImpl::Fuse() {
  if (!fused_.empty()) return;
  torch::NoGradGuard no_grad;
  // Merged in float64, so that the merge itself adds no rounding to speak of.
  auto matrix = [](const torch::Tensor& w) { return w.to(torch::kDouble).flatten(1); };
  auto as_conv = [](const torch::Tensor& m) { return m.to(torch::kFloat).view({m.size(0), m.size(1), 1, 1}); };
  const int64_t channels = classifier_->weight.size(1);
  const int last = static_cast<int>(conv_ups_.size()) - 1;
  fused_.resize(conv_ups_.size());
  for (int i = last; i >= 0; --i) {
    const ConvNormActImpl& up = *conv_ups_[i];
    assert(up.folded());
    const torch::Tensor w = matrix(up.weight());
    const torch::Tensor on_coarse = w.slice(1, 0, channels), on_skip = w.slice(1, channels);
    torch::Tensor coarse = on_coarse, bias = up.bias().to(torch::kDouble);
    if (i == last) {  // conv_up_input runs just before the first step
      coarse = on_coarse.mm(matrix(conv_up_input_->weight));
      bias = bias + on_coarse.mv(conv_up_input_->bias.to(torch::kDouble));
    }
    fused_[i].coarse_weight = as_conv(coarse);
    fused_[i].coarse_bias = bias.to(torch::kFloat);
    fused_[i].skip_weight = as_conv(on_skip.mm(matrix(skip_convs_[i]->weight)));
  }
  // As ClassifiedUpStep and RefinedUpStep compute it.
  assert(std::all_of(conv_ups_.begin(), conv_ups_.end(),
                     [](const ConvNormAct& up) { return up->activation() == Activation::kReLU; }));
  classifier_weight_ = classifier_->weight.detach().clone();
  classifier_bias_ = classifier_->bias.detach().clone();
}

void LRASPPHeadImpl::ConvertFused(torch::ScalarType type, at::MemoryFormat format) {
  for (size_t i = 0; i < fused_.size(); ++i) {
    FusedStep& step = fused_[i];
    step.coarse_bias = step.coarse_bias.to(type);
    step.coarse_weight = step.coarse_weight.to(type).contiguous(format);
    // The last step's skip weights stay float32, as the classifier's: that
    // step computes in float32 (ClassifiedUpStep).
    if (i > 0) step.skip_weight = step.skip_weight.to(type).contiguous(format);
  }
}

}  // namespace agronav::nn

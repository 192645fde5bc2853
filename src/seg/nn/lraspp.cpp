#include "lraspp.hpp"

#include <algorithm>

namespace agronav::nn {

LRASPPHeadImpl::LRASPPHeadImpl(std::vector<int> in, std::vector<int> branch, int channels, int num_classes) {
  aspp_conv_ = register_module("aspp_conv", ConvNormAct(ConvNormActOptions{in[2], channels, 1, 1, 1, 1, true, false, Activation::kReLU}));
  pool_conv_ = register_module(
      "image_pool", ConvNormAct(ConvNormActOptions{in[2], channels, 1, 1, 1, 1, false, false, Activation::kSigmoid}));
  conv_up_input_ = register_module("conv_up_input", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, channels, 1)));
  for (size_t i = 0; i < branch.size(); ++i) {
    skip_convs_.push_back(register_module("convs" + std::to_string(i),
                                          torch::nn::Conv2d(torch::nn::Conv2dOptions(in[i], branch[i], 1).bias(false))));
    conv_ups_.push_back(register_module(
        "conv_ups" + std::to_string(i),
        ConvNormAct(ConvNormActOptions{channels + branch[i], channels, 1, 1, 1, 1, true, false, Activation::kReLU})));
  }
  dropout_ = register_module("dropout", torch::nn::Dropout(0.1));
  classifier_ = register_module("conv_seg", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, num_classes, 1)));
  InitializeWeights(*this);
}

torch::Tensor LRASPPHeadImpl::forward(const std::vector<torch::Tensor>& features) {
  const torch::Tensor& deep = features.back();
  // The reference pools a fixed 49x49 window at stride (16, 20); a smaller
  // map pools all of it in that dimension (then it is global pooling there).
  const int64_t kh = std::min<int64_t>(49, deep.size(2)), kw = std::min<int64_t>(49, deep.size(3));
  const torch::Tensor pooled = torch::avg_pool2d(deep, {kh, kw}, {16, 20});
  torch::Tensor x = aspp_conv_->forward(deep) * Resize(pool_conv_->forward(pooled), {deep.size(2), deep.size(3)});
  x = conv_up_input_->forward(x);
  for (int i = static_cast<int>(skip_convs_.size()) - 1; i >= 0; --i) {
    const torch::Tensor& skip = features[i];
    x = Resize(x, {skip.size(2), skip.size(3)});
    x = torch::cat({x, skip_convs_[i]->forward(skip)}, 1);
    x = conv_ups_[i]->forward(x);
  }
  return classifier_->forward(dropout_->forward(x));
}

}  // namespace agronav::nn

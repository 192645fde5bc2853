#include "models/seg/nn/resnest.hpp"

#include <algorithm>

namespace agronav::nn {
namespace {

ConvNormAct Conv(int in, int out, int kernel, int stride, int dilation, Activation act, int groups = 1) {
  return ConvNormAct(ConvNormActOptions{in, out, kernel, stride, dilation, groups, true, false, act});
}

}  // namespace

SplitAttentionConvImpl::SplitAttentionConvImpl(int in, int channels, int dilation, int radix, int reduction)
    : channels_(channels), radix_(radix) {
  const int inter = std::max(in * radix / reduction, 32);
  conv_ = register_module("conv", Conv(in, channels * radix, 3, 1, dilation, Activation::kReLU, radix));
  fc1_ = register_module("fc1", ConvNormAct(ConvNormActOptions{channels, inter, 1, 1, 1, 1, true, true, Activation::kReLU}));
  fc2_ = register_module("fc2", torch::nn::Conv2d(torch::nn::Conv2dOptions(inter, channels * radix, 1)));
}

torch::Tensor SplitAttentionConvImpl::forward(const torch::Tensor& x) {
  const torch::Tensor y = conv_->forward(x);  // [N, radix * C, H, W]
  const int64_t n = y.size(0);
  const torch::Tensor splits = y.view({n, radix_, channels_, y.size(2), y.size(3)});
  const torch::Tensor gap = torch::adaptive_avg_pool2d(splits.sum(1), {1, 1});
  // Attention over the radix splits (rSoftMax with one cardinal group).
  const torch::Tensor attention = torch::softmax(fc2_->forward(fc1_->forward(gap)).view({n, radix_, channels_, 1, 1}), 1);
  return (splits * attention).sum(1);
}

ResNeStBottleneckImpl::ResNeStBottleneckImpl(int in, int planes, int stride, int dilation) : stride_(stride) {
  conv1_ = register_module("conv1", Conv(in, planes, 1, 1, 1, Activation::kReLU));
  conv2_ = register_module("conv2", SplitAttentionConv(planes, planes, dilation));
  conv3_ = register_module("conv3", Conv(planes, planes * 4, 1, 1, 1, Activation::kNone));
  if (stride != 1 || in != planes * 4) {
    downsample_ = true;
    downsample_conv_ = register_module("downsample", Conv(in, planes * 4, 1, 1, 1, Activation::kNone));
  }
}

torch::Tensor ResNeStBottleneckImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = conv2_->forward(conv1_->forward(x));
  // The stride is an average pool after the split attention (avg_down_stride).
  if (stride_ > 1) y = torch::avg_pool2d(y, 3, stride_, 1);
  y = conv3_->forward(y);
  torch::Tensor identity = x;
  if (downsample_) {
    // Average-pool downsampling, then the 1x1 projection (avg_down).
    if (stride_ > 1) identity = torch::avg_pool2d(identity, stride_, stride_, 0, /*ceil_mode=*/true, /*count_include_pad=*/false);
    identity = downsample_conv_->forward(identity);
  }
  return torch::relu(y + identity);
}

ResNeSt50FCN::ResNeSt50FCN(int num_classes) {
  stem_ = register_module("stem", torch::nn::Sequential(Conv(3, 32, 3, 2, 1, Activation::kReLU),
                                                        Conv(32, 32, 3, 1, 1, Activation::kReLU),
                                                        Conv(32, 64, 3, 1, 1, Activation::kReLU)));
  layers_ = register_module("layers", torch::nn::Sequential());
  const int blocks[] = {3, 4, 6, 3}, strides[] = {1, 2, 1, 1}, dilations[] = {1, 1, 2, 4};
  int in = 64;
  for (int s = 0; s < 4; ++s) {
    const int planes = 64 << s;
    for (int b = 0; b < blocks[s]; ++b) {
      // contract_dilation (the FCN base config): a stage's first block at half its dilation.
      const int dilation = b == 0 && dilations[s] > 1 ? dilations[s] / 2 : dilations[s];
      layers_->push_back(ResNeStBottleneck(in, planes, b == 0 ? strides[s] : 1, dilation));
      in = planes * 4;
    }
  }
  head1_ = register_module("head_conv1", Conv(2048, 512, 3, 1, 1, Activation::kReLU));
  head2_ = register_module("head_conv2", Conv(512, 512, 3, 1, 1, Activation::kReLU));
  head_cat_ = register_module("head_conv_cat", Conv(2048 + 512, 512, 3, 1, 1, Activation::kReLU));
  dropout_ = register_module("dropout", ShardedDropout2d(0.1));
  classifier_ = register_module("conv_seg", torch::nn::Conv2d(torch::nn::Conv2dOptions(512, num_classes, 1)));
  aux_conv_ = register_module("auxiliary_conv", Conv(1024, 256, 3, 1, 1, Activation::kReLU));
  aux_classifier_ =
      register_module("auxiliary_conv_seg", torch::nn::Conv2d(torch::nn::Conv2dOptions(256, num_classes, 1)));
  InitializeWeights(*this);
}

torch::Tensor ResNeSt50FCN::Logits(const torch::Tensor& input, torch::Tensor* stage3) {
  constexpr size_t kStage3End = 3 + 4 + 6;  // blocks of stages 1-3
  torch::Tensor x = torch::max_pool2d(stem_->forward(input), 3, 2, 1);
  for (size_t i = 0; i < layers_->size(); ++i) {
    x = layers_->ptr<ResNeStBottleneckImpl>(i)->forward(x);
    if (stage3 && i + 1 == kStage3End) *stage3 = x;
  }
  const torch::Tensor y = head2_->forward(head1_->forward(x));
  const torch::Tensor fused = head_cat_->forward(torch::cat({x, y}, 1));
  return classifier_->forward(dropout_->forward(fused));
}

torch::Tensor ResNeSt50FCN::CoarseLogits(const torch::Tensor& input) { return Logits(input, nullptr); }

SegNetwork::TrainingOutputs ResNeSt50FCN::ForwardForTraining(const torch::Tensor& input) {
  torch::Tensor stage3;
  TrainingOutputs out;
  out.logits = LogitsAtInputSize(Logits(input, &stage3), input);
  out.auxiliary = LogitsAtInputSize(aux_classifier_->forward(dropout_->forward(aux_conv_->forward(stage3))), input);
  return out;
}

}  // namespace agronav::nn

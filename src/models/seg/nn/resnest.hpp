// Internal: ResNeSt-50 with the FCN head, as the reference configures the
// ResNeSt variant (mmsegmentation fcn_s101-d8, here at depth 50): deep stem,
// split-attention bottlenecks with radix 2 and reduction 4, average-pool
// downsampling, strides (1, 2, 1, 1) and dilations (1, 1, 2, 4) (each
// stage's first block at half), i.e. output stride 8. FCN head: two 3x3 ConvBNReLU (2048 -> 512), the input
// concatenated and fused by a third, dropout 0.1, a 1x1 classifier. (The
// reference's auxiliary head on stage 3, a training-only loss term, is not
// built.)
#pragma once

#include "nn/layers.hpp"
#include "nn/sharded_dropout.hpp"
#include "models/seg/nn/networks.hpp"

namespace agronav::nn {

class SplitAttentionConvImpl : public torch::nn::Module {
 public:
  SplitAttentionConvImpl(int in, int channels, int dilation, int radix = 2, int reduction = 4);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int channels_, radix_;
  ConvNormAct conv_{nullptr}, fc1_{nullptr};
  torch::nn::Conv2d fc2_{nullptr};
};
TORCH_MODULE(SplitAttentionConv);

class ResNeStBottleneckImpl : public torch::nn::Module {
 public:
  ResNeStBottleneckImpl(int in, int planes, int stride, int dilation);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int stride_;
  ConvNormAct conv1_{nullptr}, conv3_{nullptr}, downsample_conv_{nullptr};
  SplitAttentionConv conv2_{nullptr};
  bool downsample_ = false;
};
TORCH_MODULE(ResNeStBottleneck);

class ResNeSt50FCN : public SegNetwork {
 public:
  explicit ResNeSt50FCN(int num_classes);
  torch::Tensor CoarseLogits(const torch::Tensor& x) override;
  TrainingOutputs ForwardForTraining(const torch::Tensor& x) override;
  double AuxiliaryLossWeight() const override { return 0.4; }

 private:
  // The decode head's logits; with `stage3`, also stage 3's features.
  torch::Tensor Logits(const torch::Tensor& input, torch::Tensor* stage3);

  torch::nn::Sequential stem_{nullptr}, layers_{nullptr};
  ConvNormAct head1_{nullptr}, head2_{nullptr}, head_cat_{nullptr}, aux_conv_{nullptr};
  ShardedDropout2d dropout_{nullptr};  // per channel, as mmsegmentation's decode heads
  torch::nn::Conv2d classifier_{nullptr}, aux_classifier_{nullptr};
};

}  // namespace agronav::nn

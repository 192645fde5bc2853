// Internal: MobileNetV3 (Large and Small) as the reference configures it for
// LR-ASPP: the stride of the last two downsampling stages set to 1 and
// dilations 2 and 4 instead, so that the deepest features are at 1/8
// (output stride 8). Output stride 16 keeps the first of those strides and
// halves the dilations: the same weights then compute the stride-8
// network's features at every other pixel (exactly, but for the
// squeeze-excite means), at a quarter of the cost of the deep stages.
#pragma once

#include <vector>

#include "nn/layers.hpp"

namespace agronav::nn {

enum class MobileNetV3Size { kLarge, kSmall };

class InvertedResidualImpl : public torch::nn::Module {
 public:
  InvertedResidualImpl(int in, int mid, int out, int kernel, int stride, int dilation, bool se, Activation act);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  bool residual_;
  ConvNormAct expand_{nullptr}, depthwise_{nullptr}, project_{nullptr};
  SqueezeExcite se_{nullptr};
};
TORCH_MODULE(InvertedResidual);

class MobileNetV3Impl : public torch::nn::Module {
 public:
  // output_stride: 8 or 16.
  explicit MobileNetV3Impl(MobileNetV3Size size, int output_stride = 8);
  // Features at the output indices: Large (1, 3, 16) = 16 ch at 1/2, 24 at
  // 1/4, 960 at 1/8 (or 1/16); Small (0, 1, 12) = 16 at 1/2, 16 at 1/4, 576
  // at 1/8 (or 1/16).
  std::vector<torch::Tensor> forward(torch::Tensor x);
  std::vector<int> out_channels() const { return out_channels_; }

 private:
  torch::nn::ModuleList layers_;
  std::vector<int> out_indices_;
  std::vector<int> out_channels_;
};
TORCH_MODULE(MobileNetV3);

}  // namespace agronav::nn

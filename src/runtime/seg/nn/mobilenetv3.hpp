// Internal: MobileNetV3 (Large and Small) as the reference configures it for
// LR-ASPP: the stride of the last two downsampling stages set to 1 and
// dilations 2 and 4 instead, so that the deepest features are at 1/8.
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
  explicit MobileNetV3Impl(MobileNetV3Size size);
  // Features at the output indices: Large (1, 3, 16) = 16 ch at 1/2, 24 at
  // 1/4, 960 at 1/8; Small (0, 1, 12) = 16 at 1/2, 16 at 1/4, 576 at 1/8.
  std::vector<torch::Tensor> forward(torch::Tensor x);
  std::vector<int> out_channels() const { return out_channels_; }

 private:
  torch::nn::ModuleList layers_;
  std::vector<int> out_indices_;
  std::vector<int> out_channels_;
};
TORCH_MODULE(MobileNetV3);

}  // namespace agronav::nn

// Internal: HRNetV2-W18 with the FCN head, as the reference configures it
// (mmsegmentation fcn_hr18): branch channels 18/36/72/144, stage 3 of 4
// modules and stage 4 of 3, all four branches resized to 1/4 and
// concatenated (270 channels), one 1x1 ConvBNReLU, a 1x1 classifier.
#pragma once

#include <vector>

#include "nn/layers.hpp"
#include "models/seg/nn/networks.hpp"

namespace agronav::nn {

// conv3x3-BN-ReLU, conv3x3-BN, + identity, ReLU.
class BasicBlockImpl : public torch::nn::Module {
 public:
  explicit BasicBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvNormAct conv1_{nullptr}, conv2_{nullptr};
};
TORCH_MODULE(BasicBlock);

// 1x1 (planes), 3x3 (planes), 1x1 (4 planes), + identity or projection, ReLU.
class BottleneckImpl : public torch::nn::Module {
 public:
  BottleneckImpl(int in, int planes);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvNormAct conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr}, downsample_{nullptr};
};
TORCH_MODULE(Bottleneck);

// Parallel branches of basic blocks, then every branch fused into every other.
class HRModuleImpl : public torch::nn::Module {
 public:
  explicit HRModuleImpl(const std::vector<int>& channels, int blocks = 4);
  std::vector<torch::Tensor> forward(std::vector<torch::Tensor> x);

 private:
  std::vector<int> channels_;
  std::vector<torch::nn::Sequential> branches_;
  // fuse_[i][j]: branch j brought to branch i (empty for i == j).
  std::vector<std::vector<torch::nn::Sequential>> fuse_;
};
TORCH_MODULE(HRModule);

class HRNetW18FCN : public SegNetwork {
 public:
  explicit HRNetW18FCN(int num_classes);
  torch::Tensor CoarseLogits(const torch::Tensor& x) override;

 private:
  ConvNormAct stem1_{nullptr}, stem2_{nullptr};
  torch::nn::Sequential layer1_{nullptr};
  std::vector<std::vector<torch::nn::Sequential>> transitions_;  // per stage: one entry per branch (empty: identity)
  std::vector<std::vector<HRModule>> stages_;
  ConvNormAct head_conv_{nullptr};
  torch::nn::Conv2d classifier_{nullptr};
};

}  // namespace agronav::nn

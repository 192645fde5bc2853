// Internal: the LR-ASPP head of the reference (mmsegmentation's LRASPPHead).
#pragma once

#include <vector>

#include "layers.hpp"

namespace agronav::nn {

class LRASPPHeadImpl : public torch::nn::Module {
 public:
  // in_channels: the backbone's three outputs (1/2, 1/4, 1/8);
  // branch_channels: the skip projections of the 1/2 and 1/4 features.
  LRASPPHeadImpl(std::vector<int> in_channels, std::vector<int> branch_channels, int channels, int num_classes);
  // Logits at 1/2 of the input.
  torch::Tensor forward(const std::vector<torch::Tensor>& features);

 private:
  ConvNormAct aspp_conv_{nullptr}, pool_conv_{nullptr};
  torch::nn::Conv2d conv_up_input_{nullptr};
  std::vector<torch::nn::Conv2d> skip_convs_;
  std::vector<ConvNormAct> conv_ups_;
  torch::nn::Dropout dropout_{nullptr};
  torch::nn::Conv2d classifier_{nullptr};
};
TORCH_MODULE(LRASPPHead);

}  // namespace agronav::nn

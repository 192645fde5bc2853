// Internal: the LR-ASPP head of the reference (mmsegmentation's LRASPPHead).
#pragma once

#include <vector>

#include "nn/layers.hpp"
#include "nn/sharded_dropout.hpp"

namespace agronav::nn {

class LRASPPHeadImpl : public torch::nn::Module, public FusesForInference {
 public:
  // in_channels: the backbone's three outputs (1/2, 1/4, 1/8);
  // branch_channels: the skip projections of the 1/2 and 1/4 features.
  LRASPPHeadImpl(std::vector<int> in_channels, std::vector<int> branch_channels, int channels, int num_classes);
  // Logits at 1/2 of the input.
  torch::Tensor forward(const std::vector<torch::Tensor>& features);

  // Each up-step resizes the coarse map, concatenates the projected skip and
  // applies a 1x1 convolution: with the norm folded that convolution splits
  // into a part on the coarse map, which commutes with the (linear, weights
  // summing to 1) bilinear resize and so runs at the coarse resolution, merged
  // with conv_up_input before it; and a part on the skip, merged with the
  // skip's projection. No concatenation, 4x fewer multiply-adds at the fine
  // resolution. Exact up to float rounding.
  void Fuse() override;
  void ConvertFused(torch::ScalarType type, at::MemoryFormat format) override;

 private:
  torch::Tensor Refine(torch::Tensor x, const std::vector<torch::Tensor>& features);
  // The fused steps and the classifier: logits at 1/2.
  torch::Tensor ClassifyFused(torch::Tensor x, const std::vector<torch::Tensor>& features);

  ConvNormAct aspp_conv_{nullptr}, pool_conv_{nullptr};
  torch::nn::Conv2d conv_up_input_{nullptr};
  std::vector<torch::nn::Conv2d> skip_convs_;
  std::vector<ConvNormAct> conv_ups_;
  ShardedDropout2d dropout_{nullptr};  // per channel, as mmsegmentation's decode heads
  torch::nn::Conv2d classifier_{nullptr};

  struct FusedStep {
    torch::Tensor coarse_weight, coarse_bias;  // on the coarse map, before the resize
    torch::Tensor skip_weight;                 // on the skip feature
    InferenceConvolution on_coarse, on_skip;   // on_skip unused in the last step
  };
  std::vector<FusedStep> fused_;                        // per branch, after Fuse
  torch::Tensor classifier_weight_, classifier_bias_;  // float32 copies, after Fuse
};
TORCH_MODULE(LRASPPHead);

}  // namespace agronav::nn

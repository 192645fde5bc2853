// Internal: the building blocks of the segmentation networks (libtorch).
// Every convolution that a BatchNorm follows lives in a ConvNormAct, so that
// inference can fold the norm into the convolution in one place.
#pragma once

#include <torch/torch.h>

#include "agronav/precision.hpp"

namespace agronav::nn {

enum class Activation { kNone, kReLU, kReLU6, kHardSwish, kHardSigmoid, kSigmoid };

torch::Tensor Activate(const torch::Tensor& x, Activation act);

struct ConvNormActOptions {
  int in = 0, out = 0, kernel = 1, stride = 1, dilation = 1, groups = 1;
  bool norm = true;   // BatchNorm (eps 1e-5) after the convolution
  bool bias = false;  // convolution bias (only without norm, usually)
  Activation act = Activation::kReLU;
};

class ConvNormActImpl : public torch::nn::Module {
 public:
  explicit ConvNormActImpl(const ConvNormActOptions& options);
  torch::Tensor forward(const torch::Tensor& x);
  // Folds the BatchNorm into the convolution (inference only).
  void FoldNorm();
  // Module::to() converts parameters and buffers; the folded bias is neither.
  void CastFoldedBias(torch::ScalarType type);

 private:
  ConvNormActOptions options_;
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::BatchNorm2d norm_{nullptr};
  torch::Tensor folded_bias_;  // the norm's shift (and any conv bias) after FoldNorm
  bool folded_ = false;
};
TORCH_MODULE(ConvNormAct);

// Squeeze and excitation: pool, 1x1 down (ReLU), 1x1 up (hard sigmoid), scale.
class SqueezeExciteImpl : public torch::nn::Module {
 public:
  SqueezeExciteImpl(int channels, int squeezed);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvNormAct reduce_{nullptr}, expand_{nullptr};
};
TORCH_MODULE(SqueezeExcite);

// Convolution weights in NHWC (channels-last) layout: 15-25% faster
// convolutions here, and 10x faster depthwise ones.
void ToChannelsLast(torch::nn::Module& module);

// Applies FoldNorm to every ConvNormAct below `module`.
void FoldAllNorms(torch::nn::Module& module);

// A trained network made ready for inference: eval mode, no gradients, and
// optionally BatchNorm folded, NHWC weights and bfloat16 weights (fold first:
// the norm's statistics are folded in float32).
void PrepareForInference(torch::nn::Module& module, bool fold_batchnorm, bool channels_last,
                         Precision precision = Precision::kFloat32);

// The type of a network's weights: what its input must be cast to.
torch::ScalarType WeightType(const torch::nn::Module& module);

// The reference initialization: Kaiming normal (fan out) for convolutions,
// BatchNorm weight 1 and bias 0.
void InitializeWeights(torch::nn::Module& module);

// Rounds channels as MobileNet does: to a multiple of `divisor`, not below 90%.
int MakeDivisible(double value, int divisor = 8);

// Bilinear resize, align_corners = false (the reference's `resize`).
torch::Tensor Resize(const torch::Tensor& x, torch::IntArrayRef size);

}  // namespace agronav::nn

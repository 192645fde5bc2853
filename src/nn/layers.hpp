// Internal: the building blocks of the segmentation networks (libtorch).
// Every convolution that a BatchNorm follows lives in a ConvNormAct, so that
// inference can fold the norm into the convolution in one place.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

#include "agronav/precision.hpp"
#include "nn/activation.hpp"
#include "nn/inference_convolution.hpp"

namespace agronav::nn {

struct ConvNormActOptions {
  int in = 0, out = 0, kernel = 1, stride = 1, dilation = 1, groups = 1;
  bool norm = true;   // BatchNorm (eps 1e-5) after the convolution
  bool bias = false;  // convolution bias (only without norm, usually)
  Activation act = Activation::kReLU;
  bool int8 = false;  // may run on int8 maps (calibrated, see Int8Ranges)
};

// A layer's input and output ranges for int8 maps: over the calibration
// frames, the mean of each frame's largest magnitude. Not the largest over
// all frames: measured on CRDLD's rows through the line model, that scale
// was too coarse for most frames (Avg. F 0.577 against 0.627 in fp32; the
// mean: 0.627); a rarer peak saturates instead.
struct ActivationRanges {
  float input = 0, output = 0;
};

class ConvNormActImpl : public torch::nn::Module {
 public:
  explicit ConvNormActImpl(const ConvNormActOptions& options);
  torch::Tensor forward(const torch::Tensor& x);
  // act(conv_norm(x * channel_scale) + residual): a scaled input (channel_scale
  // [N, C, 1, 1], undefined for none) and a residual (undefined for none) in
  // one call. At inference, for a 1x1 convolution of one image, the scale goes
  // into the weights (W diag(s) x = W (s x)): a few thousand products instead
  // of writing a scaled copy of the whole map; the add runs inside the
  // convolution (InferenceConvolution).
  torch::Tensor ForwardScaledPlus(const torch::Tensor& x, const torch::Tensor& channel_scale,
                                  const torch::Tensor& residual);
  // Folds the BatchNorm into the convolution (inference only).
  void FoldNorm();
  // Module::to() converts parameters and buffers; the folded bias is neither.
  void CastFoldedBias(torch::ScalarType type);
  // The convolution as it is applied: after FoldNorm, with the norm in it.
  const torch::Tensor& weight() const { return conv_->weight; }
  const torch::Tensor& bias() const { return folded_ ? folded_bias_ : conv_->bias; }
  bool folded() const { return folded_ || !norm_; }
  Activation activation() const { return options_.act; }
  bool int8_capable() const { return options_.int8; }

  const ActivationRanges& ranges() const { return ranges_; }
  void set_ranges(const ActivationRanges& ranges) { ranges_ = ranges; }
  // Runs on int8 maps from now on (folded, calibrated layers only): its
  // output is an int8 map of its output range, a float input is rounded to
  // its input range.
  void EnableInt8();
  bool int8_enabled() const { return int8_; }
  // Calibration of a layer whose output a fused computation makes in its
  // stead (the LR-ASPP head's up-steps): `y` is that output. Only while a
  // CalibrationRecorder lives, else nothing.
  void ObserveOutput(const torch::Tensor& y);

 private:
  torch::Tensor Apply(const torch::Tensor& x, const torch::Tensor& residual, const torch::Tensor& channel_scale);
  // A range's running mean over calibration_calls_ frames, with this frame's
  // largest magnitude of t.
  void FoldIntoRange(float& range, const torch::Tensor& t) const;

  ConvNormActOptions options_;
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::BatchNorm2d norm_{nullptr};
  torch::Tensor folded_bias_;  // the norm's shift (and any conv bias) after FoldNorm
  bool folded_ = false;
  ActivationRanges ranges_;
  int64_t calibration_calls_ = 0;  // the frames ranges_ is the mean of
  bool int8_ = false;
  InferenceConvolution inference_;  // the oneDNN route, once folded
};
TORCH_MODULE(ConvNormAct);

// Squeeze and excitation: pool, 1x1 down (ReLU), 1x1 up (hard sigmoid), scale.
class SqueezeExciteImpl : public torch::nn::Module {
 public:
  SqueezeExciteImpl(int channels, int squeezed);
  // The per-channel scale [N, C, 1, 1] to multiply x by: the block after it
  // applies it (ConvNormAct::ForwardScaledPlus).
  torch::Tensor Scale(const torch::Tensor& x);

 private:
  ConvNormAct reduce_{nullptr}, expand_{nullptr};
};
TORCH_MODULE(SqueezeExcite);

// A module whose inference form merges weights (linear layers that meet with
// no nonlinearity between them once the norms are folded). The merged
// weights are not parameters: the module keeps them and converts them to the
// parameters' type and layout itself.
class FusesForInference {
 public:
  virtual ~FusesForInference() = default;
  // After FoldAllNorms, in float32.
  virtual void Fuse() = 0;
  virtual void ConvertFused(torch::ScalarType type, at::MemoryFormat format) = 0;
};

// Convolution weights in NHWC (channels-last) layout: 15-25% faster
// convolutions here, and 10x faster depthwise ones.
void ToChannelsLast(torch::nn::Module& module);

// Copies the parameters and buffers of `from` into `to`, a network of the
// same structure, keeping each target tensor's layout.
void CopyWeights(const torch::nn::Module& from, torch::nn::Module& to);
// The same into a network that may have more (layers `from` lacks keep their
// own values); every tensor of `from` must have its namesake of the same
// shape in `to` (else std::invalid_argument naming it).
void CopyWeightsInto(const torch::nn::Module& from, torch::nn::Module& to);
// to = (1 - share) to + share from, for every floating-point parameter and
// buffer of two networks of the same structure (integer buffers, such as a
// norm's batch count, keep to's); std::invalid_argument naming a tensor
// without its namesake of the same shape.
void BlendWeightsInto(const torch::nn::Module& from, double share, torch::nn::Module& to);

// While one lives, the int8-capable ConvNormActs (of any network, on this
// thread) fold what they see into their ActivationRanges: run the float32
// network, norms folded, over calibration frames, one at a time.
class CalibrationRecorder {
 public:
  CalibrationRecorder();
  ~CalibrationRecorder();
  CalibrationRecorder(const CalibrationRecorder&) = delete;
  CalibrationRecorder& operator=(const CalibrationRecorder&) = delete;
};
bool CalibrationActive();

// The calibrated ranges of the ConvNormActs below `module`, by module path,
// and their return. Throws std::invalid_argument for a path that is not an
// int8-capable ConvNormAct of `module`.
std::map<std::string, ActivationRanges> Int8Ranges(torch::nn::Module& module);
void SetInt8Ranges(torch::nn::Module& module, const std::map<std::string, ActivationRanges>& ranges);

// Applies FoldNorm to every ConvNormAct below `module`.
void FoldAllNorms(torch::nn::Module& module);

// A trained network made ready for inference: eval mode, no gradients, and
// optionally BatchNorm folded (and the layers that folding leaves linear
// merged, see FusesForInference), NHWC weights and bfloat16 weights (fold
// first: the norm's statistics are folded in float32).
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

// A network's logits resized to its input's size, in float32 whatever the
// network computes in: they are scored in float32, and 8 channels resize 2x
// faster in float32 than in bfloat16. The layout stays: libtorch's argmax
// over the channels is 10x slower on planar (NCHW) logits than on NHWC ones.
torch::Tensor LogitsAtInputSize(const torch::Tensor& logits, const torch::Tensor& input);

}  // namespace agronav::nn

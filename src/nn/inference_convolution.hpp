// Internal: a convolution at inference, run by oneDNN directly, so that its
// weights are reordered into oneDNN's blocked layout once rather than on every
// call (libtorch 1.13's conv2d does it every call: 3-10 ms a frame for
// MobileNetV3-Large) and its activation and residual add run inside the
// convolution, on its float32 sums, instead of as passes over the map.
#pragma once

#include "nn/activation.hpp"

#include <torch/torch.h>

#include <memory>

namespace agronav::nn {

struct ConvolutionGeometry {
  int64_t stride = 1, padding = 0, dilation = 1, groups = 1;
};

class InferenceConvolution {
 public:
  InferenceConvolution();
  ~InferenceConvolution();
  InferenceConvolution(InferenceConvolution&&) noexcept;
  InferenceConvolution& operator=(InferenceConvolution&&) noexcept;

  // Whether oneDNN can take the call: no autograd, x channels-last, and x of
  // the weights' type (float32 or bfloat16) or an int8 map (quantized_map.hpp)
  // with float32 or bfloat16 weights.
  static bool Accepts(const torch::Tensor& x, const torch::Tensor& weight);

  // act(conv(x, weight diag(input_scale)) + bias + residual); bias, residual
  // and input_scale (per input channel, [1, I, 1, 1] or [I]) may be undefined.
  // Returns a channels-last map of x's type; for an int8 x, an int8 map of
  // scale `output_scale` where that is > 0, else a map of the weights' type.
  // An int8 x computes on int8 weights quantized per output channel (their
  // scale from `weight`, so that a scaled input needs no new primitive: the
  // scale is at most 1 in MobileNetV3) with int32 sums; an int8 residual is
  // added in float32, after the sums are scaled.
  // The primitive and the reordered weights are kept for the last input
  // shape and scales (video frames share them); weights with an input scale
  // are packed again on every call (int8 1x1 ones written straight into
  // oneDNN's layout, packed_int8_weights.hpp). Calls that oneDNN has no fast
  // kernel for, or that Accepts refuses, go through libtorch with the same
  // result. One call at a time per object, as for a module's forward.
  torch::Tensor Run(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                    const ConvolutionGeometry& geometry, Activation act, const torch::Tensor& residual = {},
                    const torch::Tensor& input_scale = {}, float output_scale = 0);

  // The oneDNN implementation of the last call ("" for the libtorch route).
  std::string Implementation() const;

 private:
  struct Plan;
  std::unique_ptr<Plan> plan_;
};

// The same result through libtorch: the route for what oneDNN does not take
// (int8 maps are computed in float32 on their values, the result quantized
// where output_scale > 0).
torch::Tensor ConvolutionThroughLibtorch(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                         const ConvolutionGeometry& geometry, Activation act,
                                         const torch::Tensor& residual, const torch::Tensor& input_scale = {},
                                         float output_scale = 0);

}  // namespace agronav::nn

// Internal: a convolution at inference, run by oneDNN directly, so that its
// weights are reordered into oneDNN's blocked layout once rather than on every
// call (libtorch 1.13's conv2d does it every call: 3-10 ms a frame for
// MobileNetV3-Large) and its activation and residual add run inside the
// convolution, on its float32 sums, instead of as passes over the map.
#pragma once

#include "activation.hpp"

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

  // Whether oneDNN can take the call: no autograd, one CPU type (float32 or
  // bfloat16) for x and the weights, x channels-last.
  static bool Accepts(const torch::Tensor& x, const torch::Tensor& weight);

  // act(conv(x, weight) + bias + residual); bias and residual may be
  // undefined. Returns a channels-last map of x's type. The primitive and the
  // reordered weights are kept for the last input shape (video frames share
  // one); `weight_is_fixed` = false for weights made anew on every call, which
  // are then reordered every call. Calls that oneDNN has no fast kernel for,
  // or that Accepts refuses, go through libtorch with the same result. One
  // call at a time per object, as for a module's forward.
  torch::Tensor Run(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                    const ConvolutionGeometry& geometry, Activation act, const torch::Tensor& residual = {},
                    bool weight_is_fixed = true);

  // The oneDNN implementation of the last call ("" for the libtorch route).
  std::string Implementation() const;

 private:
  struct Plan;
  std::unique_ptr<Plan> plan_;
};

// The same result through libtorch: the route for what oneDNN does not take.
torch::Tensor ConvolutionThroughLibtorch(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                         const ConvolutionGeometry& geometry, Activation act,
                                         const torch::Tensor& residual);

}  // namespace agronav::nn

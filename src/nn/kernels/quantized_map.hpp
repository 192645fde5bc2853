// Internal: int8 maps at inference. They are libtorch's per-tensor quantized
// tensors, channels-last, zero point 0: value = scale * integer, kQUInt8
// (0..255) after an activation that is never negative, else kQInt8
// (-128..127). Symmetric, so that oneDNN needs no zero-point arithmetic.
#pragma once

#include <torch/torch.h>

#include "nn/activation.hpp"
#include "nn/kernel_route.hpp"

namespace agronav::nn {

inline bool NeverNegative(Activation act) {
  return act == Activation::kReLU || act == Activation::kReLU6 || act == Activation::kHardSigmoid ||
         act == Activation::kSigmoid;
}

// The scale that maps [-range, range] (or [0, range]) onto the integers.
inline float Int8Scale(float range, bool never_negative) {
  return range > 0 ? range / (never_negative ? 255.0f : 127.0f) : 1.0f;
}

inline torch::Tensor EmptyInt8(torch::IntArrayRef sizes, float scale, bool never_negative) {
  return at::_empty_affine_quantized(sizes, torch::dtype(never_negative ? torch::kQUInt8 : torch::kQInt8), scale, 0,
                                     at::MemoryFormat::ChannelsLast);
}

// A float32 or bfloat16 map rounded onto kQInt8 integers of `scale`
// (to nearest even, saturating), channels-last: libtorch's quantize_per_tensor
// in one parallel pass (libtorch's took 2.4 ms for a 640x360 input).
torch::Tensor QuantizeMap(const torch::Tensor& x, float scale, KernelRoute route = FastestRoute());

// The values of a map: an int8 one dequantized to `type`, others as they are.
inline torch::Tensor Values(const torch::Tensor& t, torch::ScalarType type) {
  return t.defined() && t.is_quantized() ? t.dequantize().to(type) : t;
}

}  // namespace agronav::nn

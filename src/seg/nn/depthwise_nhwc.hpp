// Internal: a depthwise convolution on channels-last (NHWC) tensors, for
// inference. oneDNN's depthwise kernels fall off a cliff beyond dilation 2 on
// this CPU (960 channels at 45x80, 5x5, 2 threads: 1.9 ms at dilation 2, 24 ms
// float32 / 44 ms bfloat16 at dilation 4), and the reference MobileNetV3 is
// dilated by 4 in its deepest stage. This loop keeps the channels innermost,
// so every tap is one contiguous multiply-add over C.
#pragma once

#include "activation.hpp"

#include <torch/torch.h>

namespace agronav::nn {

// kFastest: AVX-512 where the CPU has it, else the portable loop (which the
// tests also run on AVX-512 machines).
enum class DepthwiseLoop { kFastest, kPortable };

// x: [N, C, H, W] float or bfloat16, channels-last; weight: [C, 1, K, K];
// bias: [C] or undefined. Zero padding `padding`, the given stride and
// dilation; accumulated in float32, `act` applied to the float32 sums (one
// pass over the map fewer, one rounding fewer). Returns [N, C, H', W']
// channels-last, of x's type. No autograd: inference only.
torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation,
                                Activation act = Activation::kNone, DepthwiseLoop loop = DepthwiseLoop::kFastest);

}  // namespace agronav::nn

// Internal: a depthwise convolution on channels-last (NHWC) tensors, for
// inference. oneDNN's fast depthwise kernel takes paddings up to 7 only, and
// the reference MobileNetV3's deepest stage is a 5x5 kernel dilated by 4
// (padding 8): there oneDNN falls back to a generic kernel (960 channels at
// 45x80, 2 threads: 25 ms float32, 44 ms bfloat16). This loop keeps the
// channels innermost, so every tap is one contiguous multiply-add over C.
#pragma once

#include "nn/activation.hpp"
#include "nn/kernel_route.hpp"

#include <torch/torch.h>

namespace agronav::nn {

// x: [N, C, H, W] float or bfloat16, channels-last; weight: [C, 1, K, K];
// bias: [C] or undefined. Zero padding `padding`, the given stride and
// dilation; accumulated in float32, `act` applied to the float32 sums (one
// pass over the map fewer, one rounding fewer). Returns [N, C, H', W']
// channels-last, of x's type. No autograd: inference only. For bfloat16 the
// kAvx512BFloat16 route uses the CPU's bfloat16 dot products.
torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation,
                                Activation act = Activation::kNone, KernelRoute route = FastestRoute());

}  // namespace agronav::nn

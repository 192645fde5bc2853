// Internal: a depthwise convolution on channels-last (NHWC) tensors, for
// inference. oneDNN's kernels for *dilated* depthwise convolutions run ~20x
// slower than its plain ones on this CPU (55 ms against 2.3 ms for 960
// channels at 45x80, 5x5, dilation 4), and the reference MobileNetV3 is
// dilated in its deepest stages. This loop keeps the channels innermost, so
// every tap is one contiguous multiply-add over C.
#pragma once

#include <torch/torch.h>

namespace agronav::nn {

// x: [N, C, H, W] float, channels-last; weight: [C, 1, K, K]; bias: [C] or
// undefined. Zero padding `padding`, the given stride and dilation. Returns
// [N, C, H', W'] channels-last. No autograd: inference only.
torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation);

}  // namespace agronav::nn

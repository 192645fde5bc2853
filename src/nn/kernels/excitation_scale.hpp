// Internal: the squeeze-and-excitation scale from a map's channel means, at
// inference. As two 1x1 convolutions of a 1x1 map each went through oneDNN:
// 10-15 us a call with its tensors, 18 calls a frame for MobileNetV3-Small,
// for a few thousand products each; here one small float32 loop.
#pragma once

#include <torch/torch.h>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// hardsigmoid(expand_weight relu(reduce_weight m + reduce_bias) + expand_bias)
// for each image's channel means m. means: [N, C, 1, 1]; reduce_weight
// [S, C, 1, 1], reduce_bias [S], expand_weight [C, S, 1, 1], expand_bias [C],
// the weights contiguous or channels-last (the same memory for 1x1); all
// float32 or bfloat16. Computed in float32 on their values (AVX-512 with
// `loop` kFastest); returns [N, C, 1, 1] of the weights' type. No autograd.
torch::Tensor ExcitationScale(const torch::Tensor& means, const torch::Tensor& reduce_weight,
                              const torch::Tensor& reduce_bias, const torch::Tensor& expand_weight,
                              const torch::Tensor& expand_bias, KernelRoute route = FastestRoute());

}  // namespace agronav::nn

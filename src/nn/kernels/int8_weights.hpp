// Internal: a convolution's weights as the int8 kernels take them: integers
// per output channel, symmetric (the largest weight of a channel is 127).
#pragma once

#include <torch/torch.h>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// Each output channel's scale, float32 [O]: its largest |weight| / 127.
torch::Tensor Int8WeightScales(const torch::Tensor& weight);

// round(weight[o][i] * input_scale[i] / scales[o]) to the nearest even,
// saturating at +-127: int8 [O, I, K, K]. `input_scale` (per input channel)
// may be undefined. Squeeze and excitation scale a 1x1 convolution's input
// on every frame; for those, one pass (AVX-512 with `loop` kFastest) that
// gives exactly the tensor formula's integers.
torch::Tensor Int8Weights(const torch::Tensor& weight, const torch::Tensor& input_scale, const torch::Tensor& scales,
                          KernelRoute route = FastestRoute());

}  // namespace agronav::nn

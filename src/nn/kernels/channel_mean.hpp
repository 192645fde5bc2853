// Internal: the mean of each channel of a channels-last map, for the
// squeeze-and-excitation blocks at inference. libtorch's adaptive average
// pooling to 1x1 took 2.9 ms a frame of MobileNetV3-Large at 640x360 in
// bfloat16 (8 blocks, 2 threads) for 29 MB read; this is one read of the map.
#pragma once

#include <torch/torch.h>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// x: [N, C, H, W], float32, bfloat16 or an int8 map (quantized_map.hpp).
// Returns [N, C, 1, 1] of x's type (float32 for an int8 map: its values),
// summed in float32. Channels-last maps take one pass (parallel over pixels,
// the partial sums added in a fixed order: the same result for the same
// thread count); others go through libtorch. No autograd.
torch::Tensor ChannelMean(const torch::Tensor& x, KernelRoute route = FastestRoute());

}  // namespace agronav::nn

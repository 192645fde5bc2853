// Internal: ReLU and ReLU6 at inference, in place on dense float32 or
// bfloat16 maps. libtorch's clamp_ on bfloat16 converts through its generic
// vector path; here the clamp runs on the raw bits: a bfloat16 widens to
// float32 exactly, and the clamped value (the input or a bound, both
// bfloat16 numbers) narrows back exactly, so no rounding is involved.
#pragma once

#include <torch/torch.h>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// x = min(max(x, lo), hi); lo and hi must be exact in x's type (0, 6, inf).
// Other types and layouts go through torch::clamp_. Returns x.
torch::Tensor& ClampInPlace(torch::Tensor& x, float lo, float hi, KernelRoute route = FastestRoute());

}  // namespace agronav::nn

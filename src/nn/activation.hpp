// Internal: the activations that follow the networks' convolutions.
#pragma once

#include <torch/torch.h>

namespace agronav::nn {

enum class Activation { kNone, kReLU, kReLU6, kHardSwish, kHardSigmoid, kSigmoid };

// At inference (no autograd) in place where it can be: x is a fresh map.
torch::Tensor Activate(const torch::Tensor& x, Activation act);

}  // namespace agronav::nn

#include "nn/activation.hpp"

#include "nn/kernels/clamp_in_place.hpp"

#include <limits>

namespace agronav::nn {

torch::Tensor Activate(const torch::Tensor& x, Activation act) {
  // At inference the fresh convolution output can be clamped in place: no
  // second map of the same size to allocate and write.
  const bool in_place = !torch::GradMode::is_enabled();
  torch::Tensor y = x;  // a handle to the same map, for the in-place functions
  switch (act) {
    case Activation::kNone: return x;
    case Activation::kReLU:
      return in_place ? ClampInPlace(y, 0.0f, std::numeric_limits<float>::infinity()) : torch::relu(x);
    case Activation::kReLU6: return in_place ? ClampInPlace(y, 0.0f, 6.0f) : torch::clamp(x, 0.0, 6.0);
    case Activation::kHardSwish: return in_place ? torch::hardswish_(y) : torch::hardswish(x);
    case Activation::kHardSigmoid: return in_place ? torch::hardsigmoid_(y) : torch::hardsigmoid(x);
    case Activation::kSigmoid: return torch::sigmoid(x);
  }
  return x;
}

}  // namespace agronav::nn

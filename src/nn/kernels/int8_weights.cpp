#include "nn/kernels/int8_weights.hpp"

#include <algorithm>
#include <cstdint>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/int8_weights_avx512.hpp"

namespace agronav::nn {
namespace {

// Divided, not multiplied by the inverse: the tensor formula's roundings.
// Adding 1.5 * 2^23 rounds to the nearest even integer in float32's default
// rounding (|v| <= 127 here), and vectorizes where nearbyint does not on
// plain x86-64. (The AVX-512 route: x86/int8_weights_avx512.cpp.)
template <class T>
void RoundScaledPortable(const T* w, const float* s, float scale, int64_t in, std::int8_t* q) {
  for (int64_t i = 0; i < in; ++i) {
    const float v = std::clamp(AsFloat(w[i]) * s[i] / scale, -127.0f, 127.0f);
    q[i] = static_cast<std::int8_t>((v + 12582912.0f) - 12582912.0f);
  }
}

// A 1x1 convolution's weights [O, I] times a scale per input channel.
template <class T>
void RoundScaled1x1(const T* w, const float* s, const float* scales, int64_t out, int64_t in, std::int8_t* q,
                    KernelRoute route) {
  auto round = RoundScaledPortable<T>;
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) round = avx512::RoundScaled;
#endif
  for (int64_t o = 0; o < out; ++o) round(w + o * in, s, scales[o], in, q + o * in);
}

}  // namespace

torch::Tensor Int8WeightScales(const torch::Tensor& weight) {
  return (weight.to(torch::kFloat).abs().amax({1, 2, 3}) / 127.0f).clamp_min_(1e-12f).contiguous();
}

torch::Tensor Int8Weights(const torch::Tensor& weight, const torch::Tensor& input_scale, const torch::Tensor& scales,
                          KernelRoute route) {
  if (input_scale.defined() && weight.size(2) == 1 && weight.size(3) == 1 && weight.is_contiguous() &&
      (weight.scalar_type() == torch::kFloat || weight.scalar_type() == torch::kBFloat16)) {
    const torch::Tensor s = input_scale.to(torch::kFloat).contiguous();
    const torch::Tensor divisors = scales.to(torch::kFloat).contiguous();
    torch::Tensor q = torch::empty(weight.sizes(), torch::kChar);
    const int64_t out = weight.size(0), in = weight.size(1);
    auto* to = q.data_ptr<std::int8_t>();
    if (weight.scalar_type() == torch::kFloat)
      RoundScaled1x1(weight.data_ptr<float>(), s.data_ptr<float>(), divisors.data_ptr<float>(), out, in, to, route);
    else
      RoundScaled1x1(reinterpret_cast<const std::uint16_t*>(weight.data_ptr<at::BFloat16>()), s.data_ptr<float>(),
                     divisors.data_ptr<float>(), out, in, to, route);
    return q;
  }
  torch::Tensor w = weight.to(torch::kFloat);
  if (input_scale.defined()) w = w * input_scale.to(torch::kFloat).view({1, -1, 1, 1});
  return (w / scales.view({-1, 1, 1, 1})).round_().clamp_(-127, 127).to(torch::kChar).contiguous();
}

}  // namespace agronav::nn

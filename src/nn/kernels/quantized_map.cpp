#include "nn/kernels/quantized_map.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cstdint>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/quantized_map_avx512.hpp"

namespace agronav::nn {
namespace {

template <class T>
void RoundPortable(const T* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale) {
  for (int64_t i = begin; i < end; ++i) {
    const float v = std::clamp(AsFloat(x[i]) * inverse_scale, -128.0f, 127.0f);
    // Adding 1.5 * 2^23 rounds to the nearest even integer in float32's
    // default rounding (|v| <= 128 here), and vectorizes where nearbyint
    // does not on plain x86-64. (The AVX-512 route: x86/quantized_map_avx512.cpp.)
    q[i] = static_cast<std::int8_t>((v + 12582912.0f) - 12582912.0f);
  }
}

template <class T>
void Round(const T* x, std::int8_t* q, int64_t count, float inverse_scale, KernelRoute route) {
  auto round = RoundPortable<T>;
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) round = avx512::Round;
#endif
  at::parallel_for(0, count, 1 << 14, [&](int64_t begin, int64_t end) { round(x, q, begin, end, inverse_scale); });
}

}  // namespace

torch::Tensor QuantizeMap(const torch::Tensor& x, float scale, KernelRoute route) {
  RECORD_FUNCTION("agronav::QuantizeMap", std::vector<c10::IValue>({x}));
  const bool bfloat16 = x.scalar_type() == torch::kBFloat16;
  const torch::Tensor values =
      (bfloat16 ? x : x.to(torch::kFloat)).contiguous(at::MemoryFormat::ChannelsLast);
  torch::Tensor q = EmptyInt8(values.sizes(), scale, false);
  auto* out = reinterpret_cast<std::int8_t*>(q.data_ptr<c10::qint8>());
  if (bfloat16)
    Round(reinterpret_cast<const std::uint16_t*>(values.data_ptr<at::BFloat16>()), out, values.numel(), 1.0f / scale, route);
  else
    Round(values.data_ptr<float>(), out, values.numel(), 1.0f / scale, route);
  return q;
}

}  // namespace agronav::nn

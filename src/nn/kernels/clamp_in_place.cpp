#include "nn/kernels/clamp_in_place.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cstdint>

#include "nn/bfloat16_bits.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

struct ClampFloat {
  static AGRONAV_LOOP_BODY void Run(float* x, int64_t n, float lo, float hi) {
    for (int64_t i = 0; i < n; ++i) x[i] = std::min(std::max(x[i], lo), hi);
  }
};

struct ClampBFloat16 {
  static AGRONAV_LOOP_BODY void Run(std::uint16_t* x, int64_t n, float lo, float hi) {
    // The clamped value is the input or a bound, both bfloat16 numbers: the
    // narrowing rounds nothing.
    for (int64_t i = 0; i < n; ++i) x[i] = FloatToBFloat16(std::min(std::max(BFloat16ToFloat(x[i]), lo), hi));
  }
};

}  // namespace

torch::Tensor& ClampInPlace(torch::Tensor& x, float lo, float hi, KernelRoute route) {
  RECORD_FUNCTION("agronav::ClampInPlace", std::vector<c10::IValue>({x}));
  const bool dense = x.is_non_overlapping_and_dense() && x.device().is_cpu();
  if (!dense || (x.scalar_type() != torch::kFloat && x.scalar_type() != torch::kBFloat16)) return x.clamp_(lo, hi);
  const int64_t n = x.numel();
  constexpr int64_t kGrain = 1 << 16;  // elements per task: small maps stay on one thread
  if (x.scalar_type() == torch::kFloat) {
    float* data = x.data_ptr<float>();
    at::parallel_for(0, n, kGrain, [&](int64_t begin, int64_t end) {
      RoutedLoop<ClampFloat>(route)(data + begin, end - begin, lo, hi);
    });
  } else {
    auto* data = reinterpret_cast<std::uint16_t*>(x.data_ptr<at::BFloat16>());
    at::parallel_for(0, n, kGrain, [&](int64_t begin, int64_t end) {
      RoutedLoop<ClampBFloat16>(route)(data + begin, end - begin, lo, hi);
    });
  }
  return x;
}

}  // namespace agronav::nn

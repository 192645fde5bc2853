#include "nn/kernels/x86/excitation_scale_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

// GCC 12 inside its intrinsics (their _mm512_undefined_ps), see avx512_lanes.hpp.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace agronav::nn::avx512 {
namespace {

template <class A, class B>
AGRONAV_AVX512 float DotLoop(const A* a, const B* b, int64_t n) {
  __m512 sum = _mm512_setzero_ps();
  for (int64_t i = 0; i < n; i += 16) {
    const __mmask16 m = FirstLanes(n - i);
    sum = _mm512_fmadd_ps(Load16(a + i, m), Load16(b + i, m), sum);
  }
  return _mm512_reduce_add_ps(sum);
}

}  // namespace

float Dot(const float* a, const float* b, int64_t n) { return DotLoop(a, b, n); }
float Dot(const float* a, const std::uint16_t* b, int64_t n) { return DotLoop(a, b, n); }
float Dot(const std::uint16_t* a, const float* b, int64_t n) { return DotLoop(a, b, n); }
float Dot(const std::uint16_t* a, const std::uint16_t* b, int64_t n) { return DotLoop(a, b, n); }

}  // namespace agronav::nn::avx512

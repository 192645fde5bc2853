#include "nn/kernels/x86/int8_weights_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

// Divided, not multiplied by the inverse: the tensor formula's roundings.
template <class T>
AGRONAV_AVX512 void RoundScaledLoop(const T* w, const float* s, float scale, int64_t in, std::int8_t* q) {
  const __m512 divisor = _mm512_set1_ps(scale), lowest = _mm512_set1_ps(-127.0f), highest = _mm512_set1_ps(127.0f);
  for (int64_t i = 0; i < in; i += 16) {
    const __mmask16 m = FirstLanes(in - i);
    const __m512 v = _mm512_div_ps(_mm512_mul_ps(Load16(w + i, m), _mm512_maskz_loadu_ps(m, s + i)), divisor);
    const __m512 clamped = _mm512_min_ps(_mm512_max_ps(v, lowest), highest);
    const __m512i rounded = _mm512_cvt_roundps_epi32(clamped, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    _mm_mask_storeu_epi8(q + i, m, _mm512_cvtsepi32_epi8(rounded));
  }
}

}  // namespace

void RoundScaled(const float* w, const float* s, float scale, int64_t in, std::int8_t* q) {
  RoundScaledLoop(w, s, scale, in, q);
}
void RoundScaled(const std::uint16_t* w, const float* s, float scale, int64_t in, std::int8_t* q) {
  RoundScaledLoop(w, s, scale, in, q);
}

}  // namespace agronav::nn::avx512

#include "nn/kernels/x86/quantized_map_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

template <class T>
AGRONAV_AVX512 void RoundLoop(const T* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale) {
  const __m512 inverse = _mm512_set1_ps(inverse_scale), lowest = _mm512_set1_ps(-128.0f), highest = _mm512_set1_ps(127.0f);
  for (int64_t i = begin; i < end; i += 16) {
    const __mmask16 m = FirstLanes(end - i);
    const __m512 v = _mm512_min_ps(_mm512_max_ps(_mm512_mul_ps(Load16(x + i, m), inverse), lowest), highest);
    const __m512i rounded = _mm512_cvt_roundps_epi32(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    _mm_mask_storeu_epi8(q + i, m, _mm512_cvtsepi32_epi8(rounded));
  }
}

}  // namespace

void Round(const float* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale) {
  RoundLoop(x, q, begin, end, inverse_scale);
}
void Round(const std::uint16_t* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale) {
  RoundLoop(x, q, begin, end, inverse_scale);
}

}  // namespace agronav::nn::avx512

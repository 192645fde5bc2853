#include "nn/kernels/x86/argmax_of_resized_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

AGRONAV_AVX512 void ResizeRowLoop(const float* row, int64_t classes, int64_t source_width, const PaddedTaps& cols,
                                  float* plane, float* out) {
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i across = _mm512_mullo_epi32(lanes, _mm512_set1_epi32(static_cast<int>(classes)));
  for (int64_t k = 0; k < classes; ++k)
    for (int64_t i = 0; i < source_width; i += 16) {
      const __mmask16 m = FirstLanes(source_width - i);
      const __m512 v = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, across, row + i * classes + k, 4);
      _mm512_mask_storeu_ps(plane + k * source_width + i, m, v);
    }
  const int64_t width = cols.size;
  for (int64_t k = 0; k < classes; ++k) {
    const float* p = plane + k * source_width;
    for (int64_t x = 0, block = 0; x < width; x += 16, ++block) {
      const __mmask16 m = FirstLanes(width - x);
      const int32_t start = cols.window[block];
      const __m512 window = start >= 0 ? _mm512_maskz_loadu_ps(FirstLanes(source_width - start), p + start)
                                       : _mm512_setzero_ps();
      __m512 sum = _mm512_setzero_ps();
      for (int64_t t = 0; t < cols.taps; ++t) {
        const int64_t at = t * width + x;
        const __m512 sample =
            start >= 0 ? _mm512_permutexvar_ps(_mm512_maskz_loadu_epi32(m, cols.local.data() + at), window)
                       : _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, _mm512_maskz_loadu_epi32(m, cols.source.data() + at), p, 4);
        sum = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, cols.weight.data() + at), sample, sum);
      }
      _mm512_mask_storeu_ps(out + k * width + x, m, sum);
    }
  }
}

}  // namespace

void ResizeRow(const float* row, int64_t classes, int64_t source_width, const PaddedTaps& cols, float* plane,
               float* out) {
  ResizeRowLoop(row, classes, source_width, cols, plane, out);
}

}  // namespace agronav::nn::avx512

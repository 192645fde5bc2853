#include "nn/kernels/x86/channel_mean_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

template <class T>
AGRONAV_AVX512 void AddPixelsLoop(const T* x, int64_t count, int64_t channels, float* sum) {
  constexpr int kVectors = 8;
  for (int64_t c0 = 0; c0 < channels; c0 += 16 * kVectors) {
    __m512 acc[kVectors];
    __mmask16 m[kVectors];
    for (int v = 0; v < kVectors; ++v) {
      const int64_t c = c0 + 16 * v;
      m[v] = c < channels ? FirstLanes(channels - c) : 0;
      acc[v] = _mm512_maskz_loadu_ps(m[v], sum + c);
    }
    for (int64_t p = 0; p < count; ++p) {
      const T* pixel = x + p * channels + c0;
      for (int v = 0; v < kVectors; ++v) acc[v] = _mm512_add_ps(acc[v], Load16(pixel + 16 * v, m[v]));
    }
    for (int v = 0; v < kVectors; ++v) _mm512_mask_storeu_ps(sum + c0 + 16 * v, m[v], acc[v]);
  }
}

}  // namespace

void AddPixels(const float* x, int64_t count, int64_t channels, float* sum) { AddPixelsLoop(x, count, channels, sum); }
void AddPixels(const std::uint16_t* x, int64_t count, int64_t channels, float* sum) {
  AddPixelsLoop(x, count, channels, sum);
}
void AddPixels(const std::int8_t* x, int64_t count, int64_t channels, float* sum) {
  AddPixelsLoop(x, count, channels, sum);
}
void AddPixels(const std::uint8_t* x, int64_t count, int64_t channels, float* sum) {
  AddPixelsLoop(x, count, channels, sum);
}

}  // namespace agronav::nn::avx512

// Internal: 16 float32 lanes of AVX-512 for the kernels' AVX-512 loops (the
// x86/*_avx512.cpp files): loads and stores of float32 and of bfloat16 (raw
// bits, widened to float32 on load, rounded on store), loads of int8
// integers. Include only from those files, and call only on a route that
// UsesAvx512 (kernel_route.hpp).
#pragma once

#include "nn/kernel_route.hpp"

#if AGRONAV_X86_KERNELS
#include <immintrin.h>

#include <cstdint>

#define AGRONAV_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl")))
// And the bfloat16 dot products (AVX512_BF16), on the kAvx512BFloat16 route.
#define AGRONAV_AVX512_BF16 __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))

// GCC 12 warns inside its own intrinsics (the self-initialized
// _mm512_undefined_epi32 of the unmasked shifts and widenings, GCC bug
// 105593, fixed in 13); nothing here reads an undefined value.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace agronav::nn {

// The first `m` lanes; the others 0.
AGRONAV_AVX512 inline __m512 Load16(const float* p, __mmask16 m) { return _mm512_maskz_loadu_ps(m, p); }
AGRONAV_AVX512 inline __m512 Load16(const std::uint16_t* p, __mmask16 m) {
  const __m512i wide = _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, p));
  return _mm512_castsi512_ps(_mm512_slli_epi32(wide, 16));  // a bfloat16 is the top half of a float32
}
AGRONAV_AVX512 inline __m512 Load16(const std::int8_t* p, __mmask16 m) {
  return _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, p)));
}
AGRONAV_AVX512 inline __m512 Load16(const std::uint8_t* p, __mmask16 m) {
  return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_maskz_loadu_epi8(m, p)));
}
// Each lane rounded to the nearest even bfloat16 as FloatToBFloat16 does
// (NaN kept quiet), in the lane's top half; the low half is garbage.
AGRONAV_AVX512 inline __m512i RoundedToBFloat16High(__m512 v) {
  const __m512i bits = _mm512_castps_si512(v);
  const __m512i odd = _mm512_and_si512(_mm512_srli_epi32(bits, 16), _mm512_set1_epi32(1));
  const __m512i rounded = _mm512_add_epi32(bits, _mm512_add_epi32(odd, _mm512_set1_epi32(0x7FFF)));
  return _mm512_mask_mov_epi32(rounded, _mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q), _mm512_set1_epi32(0x7FC00000));
}

AGRONAV_AVX512 inline void Store16(float* p, __mmask16 m, __m512 v) { _mm512_mask_storeu_ps(p, m, v); }
AGRONAV_AVX512 inline void Store16(std::uint16_t* p, __mmask16 m, __m512 v) {
  _mm256_mask_storeu_epi16(p, m, _mm512_cvtepi32_epi16(_mm512_srli_epi32(RoundedToBFloat16High(v), 16)));
}

// The mask of the first min(16, count) lanes.
inline __mmask16 FirstLanes(int64_t count) {
  return count >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << count) - 1);
}

// The mask of the first min(32, count) 16-bit lanes.
inline __mmask32 FirstLanes32(int64_t count) {
  return count >= 32 ? ~__mmask32{0} : static_cast<__mmask32>((1u << count) - 1);
}

}  // namespace agronav::nn

#pragma GCC diagnostic pop
#endif  // AGRONAV_X86_KERNELS

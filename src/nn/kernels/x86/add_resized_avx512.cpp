#include "nn/kernels/x86/add_resized_avx512.hpp"

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

enum class Combine { kAdd, kMultiply };

// On 16 float32 lanes: the blend of the four source vectors combined with `out`.
template <Combine kCombine>
AGRONAV_AVX512 inline __m512 Blended(__m512 out, __m512 a, __m512 b, __m512 c, __m512 d, __m512 wy, __m512 wx,
                                     __m512 lowest) {
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 wy0 = _mm512_sub_ps(one, wy), wx0 = _mm512_sub_ps(one, wx);
  const __m512 top = _mm512_add_ps(_mm512_mul_ps(wx0, a), _mm512_mul_ps(wx, b));
  const __m512 bottom = _mm512_add_ps(_mm512_mul_ps(wx0, c), _mm512_mul_ps(wx, d));
  const __m512 v = _mm512_add_ps(_mm512_mul_ps(wy0, top), _mm512_mul_ps(wy, bottom));
  if constexpr (kCombine == Combine::kMultiply) return _mm512_mul_ps(out, v);
  // max(lowest, sum) keeps a NaN sum, as std::max(sum, floor) does.
  return _mm512_max_ps(lowest, _mm512_add_ps(out, v));
}

template <Combine kCombine>
AGRONAV_AVX512 void BlendLoop(float* out, const float* a, const float* b, const float* c, const float* d, float wy,
                              float wx, float floor, int64_t channels) {
  const __m512 vy = _mm512_set1_ps(wy), vx = _mm512_set1_ps(wx), lowest = _mm512_set1_ps(floor);
  for (int64_t k = 0; k < channels; k += 16) {
    const __mmask16 m = FirstLanes(channels - k);
    const __m512 v = Blended<kCombine>(Load16(out + k, m), Load16(a + k, m), Load16(b + k, m), Load16(c + k, m),
                                       Load16(d + k, m), vy, vx, lowest);
    Store16(out + k, m, v);
  }
}

// bfloat16: 32 channels a load, as two float32 vectors without shuffles: a
// bfloat16 is the top half of a float32, so the odd channels are the 32-bit
// lanes with their low half cleared, the even ones the lanes shifted up.
// (GCC's vectorization of the portable loop, a widening per 16 values, ran
// at half the float32 speed though it moves half the bytes.)
AGRONAV_AVX512 inline __m512 OddChannels(__m512i x) {
  return _mm512_castsi512_ps(_mm512_and_si512(x, _mm512_set1_epi32(static_cast<int>(0xFFFF0000u))));
}
AGRONAV_AVX512 inline __m512 EvenChannels(__m512i x) { return _mm512_castsi512_ps(_mm512_slli_epi32(x, 16)); }

template <Combine kCombine>
AGRONAV_AVX512 void BlendLoop(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b,
                              const std::uint16_t* c, const std::uint16_t* d, float wy, float wx, float floor,
                              int64_t channels) {
  const __m512 vy = _mm512_set1_ps(wy), vx = _mm512_set1_ps(wx), lowest = _mm512_set1_ps(floor);
  for (int64_t k = 0; k < channels; k += 32) {
    const __mmask32 m = FirstLanes32(channels - k);
    const __m512i o = _mm512_maskz_loadu_epi16(m, out + k), pa = _mm512_maskz_loadu_epi16(m, a + k);
    const __m512i pb = _mm512_maskz_loadu_epi16(m, b + k), pc = _mm512_maskz_loadu_epi16(m, c + k);
    const __m512i pd = _mm512_maskz_loadu_epi16(m, d + k);
    const __m512i odd = RoundedToBFloat16High(Blended<kCombine>(OddChannels(o), OddChannels(pa), OddChannels(pb),
                                                                OddChannels(pc), OddChannels(pd), vy, vx, lowest));
    const __m512i even = RoundedToBFloat16High(Blended<kCombine>(EvenChannels(o), EvenChannels(pa), EvenChannels(pb),
                                                                 EvenChannels(pc), EvenChannels(pd), vy, vx, lowest));
    const __m512i high = _mm512_set1_epi32(static_cast<int>(0xFFFF0000u));
    _mm512_mask_storeu_epi16(out + k, m, _mm512_or_si512(_mm512_and_si512(odd, high), _mm512_srli_epi32(even, 16)));
  }
}

}  // namespace

void BlendAdded(float* out, const float* a, const float* b, const float* c, const float* d, float wy, float wx,
                float floor, int64_t channels) {
  BlendLoop<Combine::kAdd>(out, a, b, c, d, wy, wx, floor, channels);
}
void BlendAdded(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                const std::uint16_t* d, float wy, float wx, float floor, int64_t channels) {
  BlendLoop<Combine::kAdd>(out, a, b, c, d, wy, wx, floor, channels);
}
void BlendMultiplied(float* out, const float* a, const float* b, const float* c, const float* d, float wy, float wx,
                     float floor, int64_t channels) {
  BlendLoop<Combine::kMultiply>(out, a, b, c, d, wy, wx, floor, channels);
}
void BlendMultiplied(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                     const std::uint16_t* d, float wy, float wx, float floor, int64_t channels) {
  BlendLoop<Combine::kMultiply>(out, a, b, c, d, wy, wx, floor, channels);
}

}  // namespace agronav::nn::avx512

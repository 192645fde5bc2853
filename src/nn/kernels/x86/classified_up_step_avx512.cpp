#include "nn/kernels/x86/classified_up_step_avx512.hpp"

#include <cstring>
#include <type_traits>

#include "nn/kernels/x86/avx512_lanes.hpp"

// GCC 12 inside its intrinsics (their _mm512_undefined_ps), see avx512_lanes.hpp.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace agronav::nn::avx512 {
namespace {

// Lane c of the result: the sum of v[c]'s 16 lanes, for c < kVectors (8 or
// 16; the lanes past 8 are garbage for 8). A reduction tree that halves the
// partial sums of two vectors into one at each level.
template <int kVectors>
AGRONAV_AVX512 inline __m512 LaneSums(const __m512 (&v)[kVectors]) {
  static_assert(kVectors == 8 || kVectors == 16);
  // Level 1: lanes 0-7 of s[i] are eight partial sums of v[2i], lanes 8-15 of v[2i+1].
  __m512 s[kVectors / 2];
#pragma GCC unroll 8
  for (int i = 0; i < kVectors / 2; ++i)
    s[i] = _mm512_add_ps(_mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0x44),
                         _mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0xEE));
  // Level 2: 128-bit block b of t[i] holds four partial sums of v[4i + b].
  __m512 t[kVectors / 4];
#pragma GCC unroll 4
  for (int i = 0; i < kVectors / 4; ++i)
    t[i] = _mm512_add_ps(_mm512_shuffle_f32x4(s[2 * i], s[2 * i + 1], 0x88),
                         _mm512_shuffle_f32x4(s[2 * i], s[2 * i + 1], 0xDD));
  // Level 3: block b of u[i] holds two partial sums of v[8i + b], then two of v[8i + 4 + b].
  __m512 u[2];
#pragma GCC unroll 2
  for (int i = 0; i < kVectors / 8; ++i)
    u[i] = _mm512_add_ps(_mm512_shuffle_ps(t[2 * i], t[2 * i + 1], _MM_SHUFFLE(1, 0, 1, 0)),
                         _mm512_shuffle_ps(t[2 * i], t[2 * i + 1], _MM_SHUFFLE(3, 2, 3, 2)));
  if constexpr (kVectors == 8) u[1] = u[0];
  // Level 4: lane 4b + m holds the sum of v[b + 4m].
  const __m512 sums = _mm512_add_ps(_mm512_shuffle_ps(u[0], u[1], _MM_SHUFFLE(2, 0, 2, 0)),
                                    _mm512_shuffle_ps(u[0], u[1], _MM_SHUFFLE(3, 1, 3, 1)));
  const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  return _mm512_permutexvar_ps(order, sums);
}

// Each of kPixels pixels' C = 16 kBlocks channels: the blended coarse rows
// resized along the width.
template <int kBlocks, int kPixels>
AGRONAV_AVX512 inline void Interpolate(const float* blended, const BilinearTap* taps, __m512 (&h)[kPixels][kBlocks]) {
  constexpr int64_t kChannels = 16 * kBlocks;
#pragma GCC unroll 2
  for (int p = 0; p < kPixels; ++p) {
    const float* a = blended + taps[p].lo * kChannels;
    const float* b = blended + taps[p].hi * kChannels;
    const __m512 hi = _mm512_set1_ps(taps[p].w_hi), lo = _mm512_set1_ps(1.0f - taps[p].w_hi);
#pragma GCC unroll 8
    for (int j = 0; j < kBlocks; ++j)
      h[p][j] = _mm512_fmadd_ps(hi, _mm512_loadu_ps(b + 16 * j), _mm512_mul_ps(lo, _mm512_loadu_ps(a + 16 * j)));
  }
}

template <int kBlocks>
AGRONAV_AVX512 inline void Relu(__m512 (&h)[kBlocks]) {
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 8
  for (int j = 0; j < kBlocks; ++j) h[j] = _mm512_max_ps(zero, h[j]);  // max(0, NaN) keeps the NaN
}

// A pixel's K logits from its kClasses (8 or 16 >= K) per-class partial sums.
template <int kClasses>
AGRONAV_AVX512 inline void StoreLogits(const __m512 (&sums)[kClasses], const StepWeights& w, float* out) {
  const __m512 bias = _mm512_maskz_loadu_ps(FirstLanes(kClasses), w.bias.data());
  _mm512_mask_storeu_ps(out, FirstLanes(w.classes), _mm512_add_ps(LaneSums(sums), bias));
}

// kPixels pixels (1 or 2: two share each weight load) of a row, float32
// products, their C = 16 kBlocks channels in registers; kClasses (8 or 16) >= K.
template <int kBlocks, int kClasses, int kPixels>
AGRONAV_AVX512 inline void PixelsFloat32(const float* skip, const float* blended, const BilinearTap* taps,
                                         const StepWeights& w, float* out) {
  constexpr int64_t kChannels = 16 * kBlocks;
  __m512 h[kPixels][kBlocks];
  Interpolate(blended, taps, h);
  const float* wk = w.skip.data();
  for (int64_t k = 0; k < w.inputs; ++k, wk += kChannels) {
    __m512 v[kPixels];
#pragma GCC unroll 2
    for (int p = 0; p < kPixels; ++p) v[p] = _mm512_set1_ps(skip[p * w.inputs + k]);
#pragma GCC unroll 8
    for (int j = 0; j < kBlocks; ++j) {
      const __m512 weight = _mm512_loadu_ps(wk + 16 * j);
#pragma GCC unroll 2
      for (int p = 0; p < kPixels; ++p) h[p][j] = _mm512_fmadd_ps(weight, v[p], h[p][j]);
    }
  }
#pragma GCC unroll 2
  for (int p = 0; p < kPixels; ++p) {
    Relu(h[p]);
    __m512 sums[kClasses];
#pragma GCC unroll 16
    for (int c = 0; c < kClasses; ++c) {
      const float* wc = w.classifier.data() + c * kChannels;
      sums[c] = _mm512_mul_ps(_mm512_loadu_ps(wc), h[p][0]);
#pragma GCC unroll 8
      for (int j = 1; j < kBlocks; ++j) sums[c] = _mm512_fmadd_ps(_mm512_loadu_ps(wc + 16 * j), h[p][j], sums[c]);
    }
    StoreLogits(sums, w, out + p * w.classes);
  }
}

// The classifier on kPixels pixels' rounded ReLU outputs.
template <int kBlocks, int kClasses, int kPixels>
AGRONAV_AVX512_BF16 inline void ClassifyPairs(const __m512bh (&pairs)[kPixels][kBlocks / 2], const StepWeights& w,
                                              float* out) {
  constexpr int64_t kChannels = 16 * kBlocks;
  // The pixels share each classifier weight load.
  __m512 sums[kPixels][kClasses];
#pragma GCC unroll 16
  for (int c = 0; c < kClasses; ++c) {
    const std::uint16_t* wc = w.classifier_bfloat16.data() + c * kChannels;
#pragma GCC unroll 2
    for (int p = 0; p < kPixels; ++p) sums[p][c] = _mm512_setzero_ps();
#pragma GCC unroll 4
    for (int m = 0; m < kBlocks / 2; ++m) {
      const __m512bh weight = (__m512bh)_mm512_loadu_si512(wc + 32 * m);
#pragma GCC unroll 2
      for (int p = 0; p < kPixels; ++p) sums[p][c] = _mm512_dpbf16_ps(sums[p][c], pairs[p][m], weight);
    }
  }
#pragma GCC unroll 2
  for (int p = 0; p < kPixels; ++p) StoreLogits(sums[p], w, out + p * w.classes);
}

// The same with bfloat16 products (the CPU's dot products of pairs, float32
// sums): pairs of skip inputs, and pairs of channels into the classifier
// (the ReLU's output rounded to bfloat16). kBlocks even. kClasses 0: no
// classifier, the ReLU output is stored: rounded to bfloat16 (O uint16_t), or
// to the nearest even integer of the int8 map's scale, saturating (O
// uint8_t); C values a pixel.
template <int kBlocks, int kClasses, int kPixels, class O>
AGRONAV_AVX512_BF16 inline void PixelsBFloat16(const std::uint16_t* skip, const float* blended,
                                               const BilinearTap* taps, const StepWeights& w, O* out) {
  static_assert(kBlocks % 2 == 0);
  constexpr int64_t kChannels = 16 * kBlocks;
  __m512 h[kPixels][kBlocks];
  Interpolate(blended, taps, h);
  const std::uint16_t* wk = w.skip_pairs.data();
  for (int64_t k = 0; k < w.paired_inputs; k += 2, wk += 2 * kChannels) {
    __m512bh v[kPixels];
#pragma GCC unroll 2
    for (int p = 0; p < kPixels; ++p) {
      std::uint32_t pair;  // inputs k and k + 1, k in the low half as in the weights' pairs
      std::memcpy(&pair, skip + p * w.paired_inputs + k, sizeof pair);
      v[p] = (__m512bh)_mm512_set1_epi32(static_cast<int>(pair));
    }
#pragma GCC unroll 8
    for (int j = 0; j < kBlocks; ++j) {
      const __m512bh weight = (__m512bh)_mm512_loadu_si512(wk + 32 * j);
#pragma GCC unroll 2
      for (int p = 0; p < kPixels; ++p) h[p][j] = _mm512_dpbf16_ps(h[p][j], weight, v[p]);
    }
  }
  __m512bh pairs[kPixels][kBlocks / 2];  // element e of pairs[p][m]: channel 32 m + e
#pragma GCC unroll 2
  for (int p = 0; p < kPixels; ++p) Relu(h[p]);
  if constexpr (std::is_same_v<O, std::uint8_t>) {
    static_assert(kClasses == 0);
    const __m512 inverse = _mm512_set1_ps(w.output_inverse_scale);
#pragma GCC unroll 2
    for (int p = 0; p < kPixels; ++p)
#pragma GCC unroll 8
      for (int j = 0; j < kBlocks; ++j) {
        const __m512i q = _mm512_cvt_roundps_epi32(_mm512_mul_ps(h[p][j], inverse),
                                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + p * kChannels + 16 * j), _mm512_cvtusepi32_epi8(q));
      }
    return;
  }
#pragma GCC unroll 2
  for (int p = 0; p < kPixels; ++p)
#pragma GCC unroll 4
    for (int m = 0; m < kBlocks / 2; ++m) pairs[p][m] = _mm512_cvtne2ps_pbh(h[p][2 * m + 1], h[p][2 * m]);
  if constexpr (kClasses == 0) {
#pragma GCC unroll 2
    for (int p = 0; p < kPixels; ++p)
#pragma GCC unroll 4
      for (int m = 0; m < kBlocks / 2; ++m) _mm512_storeu_si512(out + p * kChannels + 32 * m, (__m512i)pairs[p][m]);
  } else {
    ClassifyPairs<kBlocks, kClasses, kPixels>(pairs, w, out);
  }
}

template <int kBlocks, int kClasses>
AGRONAV_AVX512 void RowFloat32(const float* skip, const float* blended, const BilinearTap* taps, int64_t width,
                               const StepWeights& w, float* out) {
  int64_t x = 0;
  for (; x + 2 <= width; x += 2)
    PixelsFloat32<kBlocks, kClasses, 2>(skip + x * w.inputs, blended, taps + x, w, out + x * w.classes);
  if (x < width) PixelsFloat32<kBlocks, kClasses, 1>(skip + x * w.inputs, blended, taps + x, w, out + x * w.classes);
}

template <int kBlocks, int kClasses, class O = float>
AGRONAV_AVX512_BF16 void RowBFloat16(const std::uint16_t* skip, const float* blended, const BilinearTap* taps,
                                     int64_t width, const StepWeights& w, O* out) {
  const int64_t stride = w.paired_inputs, per_pixel = kClasses == 0 ? w.channels : w.classes;
  int64_t x = 0;
  for (; x + 2 <= width; x += 2)
    PixelsBFloat16<kBlocks, kClasses, 2>(skip + x * stride, blended, taps + x, w, out + x * per_pixel);
  if (x < width) PixelsBFloat16<kBlocks, kClasses, 1>(skip + x * stride, blended, taps + x, w, out + x * per_pixel);
}

template <int kBlocks>
RowLoop Float32For(int64_t classes) {
  return {classes <= 8 ? RowFloat32<kBlocks, 8> : RowFloat32<kBlocks, 16>, nullptr};
}

template <int kBlocks>
RowLoop BFloat16For(int64_t classes) {
  if (classes == 0)
    return {nullptr, nullptr, RowBFloat16<kBlocks, 0, std::uint16_t>, RowBFloat16<kBlocks, 0, std::uint8_t>};
  return {nullptr, classes <= 8 ? RowBFloat16<kBlocks, 8> : RowBFloat16<kBlocks, 16>, nullptr};
}

// out = (1 - wy) top + wy bottom, and a row of any input type as float32.
template <class T>
AGRONAV_AVX512 void BlendRowsLoop(const T* top, const T* bottom, float wy, int64_t count, float* out) {
  const __m512 hi = _mm512_set1_ps(wy), lo = _mm512_set1_ps(1.0f - wy);
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    Store16(out + i, m, _mm512_fmadd_ps(hi, Load16(bottom + i, m), _mm512_mul_ps(lo, Load16(top + i, m))));
  }
}

template <class T>
AGRONAV_AVX512 void ToFloatLoop(const T* in, int64_t count, float* out) {
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    Store16(out + i, m, Load16(in + i, m));
  }
}

// int8 or bfloat16 values as bfloat16 (exact), with the CPU's conversion.
template <class T>
AGRONAV_AVX512_BF16 void ToBFloat16Loop(const T* in, int64_t count, std::uint16_t* out) {
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    _mm256_mask_storeu_epi16(out + i, m, (__m256i)_mm512_cvtneps_pbh(Load16(in + i, m)));
  }
}

}  // namespace

RowLoop UpStepRowLoop(int64_t channels, int64_t classes, bool bfloat16_products) {
  if (bfloat16_products) {
    switch (channels / 32) {
      case 1: return BFloat16For<2>(classes);
      case 2: return BFloat16For<4>(classes);
      case 3: return BFloat16For<6>(classes);
      default: return BFloat16For<8>(classes);
    }
  }
  switch (channels / 16) {
    case 1: return Float32For<1>(classes);
    case 2: return Float32For<2>(classes);
    case 3: return Float32For<3>(classes);
    case 4: return Float32For<4>(classes);
    case 5: return Float32For<5>(classes);
    case 6: return Float32For<6>(classes);
    case 7: return Float32For<7>(classes);
    default: return Float32For<8>(classes);
  }
}

void BlendRows(const float* top, const float* bottom, float wy, int64_t count, float* out) {
  BlendRowsLoop(top, bottom, wy, count, out);
}
void BlendRows(const std::uint16_t* top, const std::uint16_t* bottom, float wy, int64_t count, float* out) {
  BlendRowsLoop(top, bottom, wy, count, out);
}

void ToFloat(const std::uint16_t* in, int64_t count, float* out) { ToFloatLoop(in, count, out); }
void ToFloat(const std::int8_t* in, int64_t count, float* out) { ToFloatLoop(in, count, out); }
void ToFloat(const std::uint8_t* in, int64_t count, float* out) { ToFloatLoop(in, count, out); }

void ToBFloat16(const float* in, int64_t count, std::uint16_t* out) { ToBFloat16Loop(in, count, out); }
void ToBFloat16(const std::uint16_t* in, int64_t count, std::uint16_t* out) { ToBFloat16Loop(in, count, out); }
void ToBFloat16(const std::int8_t* in, int64_t count, std::uint16_t* out) { ToBFloat16Loop(in, count, out); }
void ToBFloat16(const std::uint8_t* in, int64_t count, std::uint16_t* out) { ToBFloat16Loop(in, count, out); }

}  // namespace agronav::nn::avx512

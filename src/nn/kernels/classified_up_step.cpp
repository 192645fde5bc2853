#include "nn/kernels/classified_up_step.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/bilinear_taps.hpp"
#include "nn/kernels/float_lanes.hpp"
#include "nn/kernels/quantized_map.hpp"
#include "nn/kernels/x86/avx512_lanes.hpp"
#include "nn/routed_loop.hpp"

// RowPlain's vectors (float_lanes.hpp) never cross a call: GCC's ABI note
// for the builds without AVX, given at the end of the file, does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace agronav::nn {
namespace {

// The weights as the loops read them.
struct StepWeights {
  int64_t inputs = 0, channels = 0, classes = 0;
  std::vector<float> skip;        // [S][C]: input k's weight for each channel, times an int8 skip's scale
  std::vector<float> classifier;  // [K rounded up to 8 or 16][C], the rows past K zero
  std::vector<float> bias;        // as many, the same padding
  std::vector<float> classifier_by_channel;  // the classifier transposed, [C][K rounded up]: the plain loop's
  // For bfloat16 products only: S rounded up to even; the skip weights of
  // inputs 2i and 2i + 1 side by side, [S / 2][C][2]; the classifier's.
  int64_t paired_inputs = 0;
  std::vector<std::uint16_t> skip_pairs, classifier_bfloat16;
  float output_inverse_scale = 0;  // RefinedUpStep's int8 output: 1 / its scale
};

StepWeights WeightsOf(const torch::Tensor& skip_weight, const torch::Tensor& classifier_weight,
                      const torch::Tensor& classifier_bias, float skip_scale, bool bfloat16) {
  StepWeights w;
  w.channels = skip_weight.size(0);
  w.inputs = skip_weight.size(1);
  w.classes = classifier_weight.defined() ? classifier_weight.size(0) : 0;  // 0: no classifier (RefinedUpStep)
  const int64_t padded = w.classes <= 8 ? 8 : (w.classes + 15) / 16 * 16;
  const torch::Tensor skip = (skip_weight.to(torch::kFloat).reshape({w.channels, w.inputs}) * skip_scale).t().contiguous();
  w.skip.assign(skip.data_ptr<float>(), skip.data_ptr<float>() + skip.numel());
  if (w.classes > 0) {
    const torch::Tensor classifier = classifier_weight.to(torch::kFloat).reshape({w.classes, w.channels}).contiguous();
    w.classifier.assign(padded * w.channels, 0.0f);
    std::copy_n(classifier.data_ptr<float>(), classifier.numel(), w.classifier.begin());
    const torch::Tensor bias = classifier_bias.to(torch::kFloat).contiguous();
    w.bias.assign(padded, 0.0f);
    std::copy_n(bias.data_ptr<float>(), w.classes, w.bias.begin());
    w.classifier_by_channel.resize(w.classifier.size());
    for (int64_t k = 0; k < padded; ++k)
      for (int64_t c = 0; c < w.channels; ++c) w.classifier_by_channel[c * padded + k] = w.classifier[k * w.channels + c];
  }
  if (!bfloat16) return w;
  w.paired_inputs = (w.inputs + 1) / 2 * 2;
  w.skip_pairs.assign(w.paired_inputs * w.channels, 0);
  for (int64_t k = 0; k < w.inputs; ++k)
    for (int64_t c = 0; c < w.channels; ++c)
      w.skip_pairs[(k / 2 * w.channels + c) * 2 + k % 2] = FloatToBFloat16(w.skip[k * w.channels + c]);
  w.classifier_bfloat16.resize(w.classifier.size());
  std::transform(w.classifier.begin(), w.classifier.end(), w.classifier_bfloat16.begin(), FloatToBFloat16);
  return w;
}

// One output row: `width` pixels of `skip`, `blended` (the coarse map's two
// source rows blended for this row, C float32 values per coarse pixel), `taps`
// along the width; writes K logits per pixel. Float32 products take S float32
// values per pixel, bfloat16 ones S rounded up to even bfloat16 values.
template <class T, class O = float>
using RowFunction = void (*)(const T* skip, const float* blended, const BilinearTap* taps, int64_t width,
                             const StepWeights& w, O* out);

// Which loop a call runs: one of them is set (the refines both, the output's
// type picks). `refine`: no classifier, the ReLU's output stored as bfloat16;
// `refine_int8`: as the integers of an int8 map (RefinedUpStep).
struct RowLoop {
  RowFunction<float> float32 = nullptr;
  RowFunction<std::uint16_t> bfloat16 = nullptr;
  RowFunction<std::uint16_t, std::uint16_t> refine = nullptr;
  RowFunction<std::uint16_t, std::uint8_t> refine_int8 = nullptr;
};

// The plain loop (the portable and AVX2 routes), also for shapes the
// AVX-512 one does not take, in GCC's vectors (float_lanes.hpp): pixels in
// blocks of kPlainPixels, 16 channels at a time, so that each weight load
// serves the block's pixels and the block's 12 sums stay in registers (one
// pixel at a time the loop waited on its loads: 14.5 ms for the head's last
// step at 640x360 on an AVX2 EPYC, slower than the steps one by one in
// oneDNN); the ReLU's outputs go through a small buffer into the
// classifier, eight classes of kPlainPixels pixels at a time. In eight
// scalar locals GCC 12 did not vectorise it. Each sum keeps its order: a
// channel's blend, then its skip inputs in order; a class's channels in
// order (the same values whatever the block).
constexpr int kPlainPixels = 6;

struct RowPlain {
  // hidden[p][c] = relu(blend + skip conv) of pixel p for the channels
  // [c_begin, c_end), kVectors vectors of channels at a time (c_end -
  // c_begin a multiple of them).
  template <int kPixels, int kVectors>
  static AGRONAV_LOOP_BODY void Hidden(const float* skip, const float* blended, const BilinearTap* taps,
                                       const StepWeights& w, int64_t c_begin, int64_t c_end, float* hidden) {
    const int64_t s_count = w.inputs, c_count = w.channels;
    for (int64_t c = c_begin; c + kVectors * kFloatLanes <= c_end; c += kVectors * kFloatLanes) {
      FloatLanes h[kPixels][kVectors];
#pragma GCC unroll 6
      for (int p = 0; p < kPixels; ++p) {
        const float* a = blended + taps[p].lo * c_count + c;
        const float* b = blended + taps[p].hi * c_count + c;
        const float hi = taps[p].w_hi, lo = 1.0f - hi;
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j)
          h[p][j] = lo * LoadLanes(a + j * kFloatLanes) + hi * LoadLanes(b + j * kFloatLanes);
      }
      const float* wk = w.skip.data() + c;
      for (int64_t k = 0; k < s_count; ++k, wk += c_count) {
        FloatLanes weight[kVectors];
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j) weight[j] = LoadLanes(wk + j * kFloatLanes);
#pragma GCC unroll 6
        for (int p = 0; p < kPixels; ++p) {
          const float v = skip[p * s_count + k];
#pragma GCC unroll 2
          for (int j = 0; j < kVectors; ++j) h[p][j] += weight[j] * v;
        }
      }
#pragma GCC unroll 6
      for (int p = 0; p < kPixels; ++p)
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j)
          StoreLanes(hidden + p * c_count + c + j * kFloatLanes, MaxLanes(h[p][j], 0.0f));
    }
  }

  // The channels past the last multiple of 8, one at a time.
  template <int kPixels>
  static AGRONAV_LOOP_BODY void HiddenTail(const float* skip, const float* blended, const BilinearTap* taps,
                                           const StepWeights& w, int64_t c_begin, float* hidden) {
    const int64_t s_count = w.inputs, c_count = w.channels;
    for (int p = 0; p < kPixels; ++p) {
      const float* a = blended + taps[p].lo * c_count;
      const float* b = blended + taps[p].hi * c_count;
      const float hi = taps[p].w_hi, lo = 1.0f - hi;
      for (int64_t c = c_begin; c < c_count; ++c) {
        float v = lo * a[c] + hi * b[c];
        for (int64_t k = 0; k < s_count; ++k) v += w.skip[k * c_count + c] * skip[p * s_count + k];
        hidden[p * c_count + c] = std::max(v, 0.0f);
      }
    }
  }

  template <int kPixels>
  static AGRONAV_LOOP_BODY void Classes(const float* hidden, const StepWeights& w, float* out) {
    const int64_t c_count = w.channels;
    const int64_t k_padded = static_cast<int64_t>(w.bias.size());  // a multiple of kFloatLanes
    for (int64_t k0 = 0; k0 < k_padded; k0 += kFloatLanes) {
      FloatLanes sums[kPixels] = {};
      const float* wc = w.classifier_by_channel.data() + k0;
      for (int64_t ch = 0; ch < c_count; ++ch, wc += k_padded) {
        const FloatLanes weight = LoadLanes(wc);
#pragma GCC unroll 6
        for (int p = 0; p < kPixels; ++p) sums[p] += weight * hidden[p * c_count + ch];
      }
      for (int p = 0; p < kPixels; ++p)
        for (int64_t j = 0; j < kFloatLanes && k0 + j < w.classes; ++j)
          out[p * w.classes + k0 + j] = w.bias[k0 + j] + sums[p][j];
    }
  }

  template <int kPixels>
  static AGRONAV_LOOP_BODY void Pixels(const float* skip, const float* blended, const BilinearTap* taps,
                                       const StepWeights& w, float* hidden, float* out) {
    const int64_t c_count = w.channels;
    const int64_t c16 = c_count / (2 * kFloatLanes) * (2 * kFloatLanes), c8 = c_count / kFloatLanes * kFloatLanes;
    Hidden<kPixels, 2>(skip, blended, taps, w, 0, c16, hidden);
    Hidden<kPixels, 1>(skip, blended, taps, w, c16, c8, hidden);
    HiddenTail<kPixels>(skip, blended, taps, w, c8, hidden);
    Classes<kPixels>(hidden, w, out);
  }

  static AGRONAV_LOOP_BODY void Run(const float* skip, const float* blended, const BilinearTap* taps, int64_t width,
                                    const StepWeights& w, float* out) {
    std::vector<float> hidden(kPlainPixels * w.channels);
    int64_t x = 0;
    for (; x + kPlainPixels <= width; x += kPlainPixels)
      Pixels<kPlainPixels>(skip + x * w.inputs, blended, taps + x, w, hidden.data(), out + x * w.classes);
    for (; x < width; ++x) Pixels<1>(skip + x * w.inputs, blended, taps + x, w, hidden.data(), out + x * w.classes);
  }
};

#if AGRONAV_X86_KERNELS
#pragma GCC diagnostic push
// GCC 12 inside its intrinsics (their _mm512_undefined_ps), see avx512_lanes.hpp.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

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

// out = (1 - wy) top + wy bottom, and a row of any input type as float32.
template <class T>
AGRONAV_AVX512 void BlendRowsAvx512(const T* top, const T* bottom, float wy, int64_t count, float* out) {
  const __m512 hi = _mm512_set1_ps(wy), lo = _mm512_set1_ps(1.0f - wy);
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    Store16(out + i, m, _mm512_fmadd_ps(hi, Load16(bottom + i, m), _mm512_mul_ps(lo, Load16(top + i, m))));
  }
}

template <class T>
AGRONAV_AVX512 void ToFloatAvx512(const T* in, int64_t count, float* out) {
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    Store16(out + i, m, Load16(in + i, m));
  }
}

// int8 or bfloat16 values as bfloat16 (exact), with the CPU's conversion.
template <class T>
AGRONAV_AVX512_BF16 void ToBFloat16Avx512(const T* in, int64_t count, std::uint16_t* out) {
  for (int64_t i = 0; i < count; i += 16) {
    const __mmask16 m = FirstLanes(count - i);
    _mm256_mask_storeu_epi16(out + i, m, (__m256i)_mm512_cvtneps_pbh(Load16(in + i, m)));
  }
}

#pragma GCC diagnostic pop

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

#endif  // AGRONAV_X86_KERNELS

bool AVX512Takes(int64_t channels, int64_t classes) { return channels % 16 == 0 && channels <= 128 && classes <= 16; }

bool TakesBFloat16(bool no_float32_map, int64_t channels, int64_t classes, KernelRoute route) {
  return no_float32_map && route == KernelRoute::kAvx512BFloat16 && AVX512Takes(channels, classes) &&
         channels % 32 == 0;
}

RowLoop ChooseLoop(int64_t channels, int64_t classes, KernelRoute route, bool bfloat16) {
#if AGRONAV_X86_KERNELS
  if (bfloat16) {
    switch (channels / 32) {
      case 1: return BFloat16For<2>(classes);
      case 2: return BFloat16For<4>(classes);
      case 3: return BFloat16For<6>(classes);
      default: return BFloat16For<8>(classes);
    }
  }
  if (UsesAvx512(route) && AVX512Takes(channels, classes)) {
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
#endif
  assert(!bfloat16);
  return {RoutedLoop<RowPlain>(route), nullptr};
}

template <class T>
void BlendRows(const T* top, const T* bottom, float wy, int64_t count, float* out, bool avx512) {
#if AGRONAV_X86_KERNELS
  if (avx512) return BlendRowsAvx512(top, bottom, wy, count, out);
#endif
  for (int64_t i = 0; i < count; ++i) out[i] = (1.0f - wy) * AsFloat(top[i]) + wy * AsFloat(bottom[i]);
}

// A row of skip values as float32 (for float32 products): float32 maps as
// they are, others converted into `buffer`.
template <class S>
const float* Float32Row(const S* in, int64_t count, std::vector<float>& buffer, bool avx512) {
  if constexpr (std::is_same_v<S, float>) {
    return in;
  } else {
    buffer.resize(count);
#if AGRONAV_X86_KERNELS
    if (avx512) {
      ToFloatAvx512(in, count, buffer.data());
      return buffer.data();
    }
#endif
    for (int64_t i = 0; i < count; ++i) buffer[i] = AsFloat(in[i]);
    return buffer.data();
  }
}

// The same as bfloat16, each pixel's values padded to an even count (exact
// for int8 maps and bfloat16 ones).
template <class S>
const std::uint16_t* BFloat16Row(const S* in, int64_t width, const StepWeights& w, std::vector<std::uint16_t>& buffer) {
  if constexpr (std::is_same_v<S, std::uint16_t>) {
    if (w.paired_inputs == w.inputs) return in;
  }
  buffer.resize(width * w.paired_inputs);
  if (w.paired_inputs == w.inputs) {
#if AGRONAV_X86_KERNELS
    ToBFloat16Avx512(in, width * w.inputs, buffer.data());
#else
    for (int64_t i = 0; i < width * w.inputs; ++i) buffer[i] = FloatToBFloat16(AsFloat(in[i]));
#endif
  } else {
    for (int64_t x = 0; x < width; ++x) {
      for (int64_t k = 0; k < w.inputs; ++k)
        buffer[x * w.paired_inputs + k] = FloatToBFloat16(AsFloat(in[x * w.inputs + k]));
      buffer[x * w.paired_inputs + w.inputs] = 0;  // the pad of the last pair
    }
  }
  return buffer.data();
}

struct Geometry {
  int64_t n, height, width, coarse_height, coarse_width;
};

// RowLoop's refine for an output of type O (bfloat16 bits or int8 integers).
template <class O>
RowFunction<std::uint16_t, O> RefineFor(const RowLoop& loop) {
  if constexpr (std::is_same_v<O, std::uint16_t>)
    return loop.refine;
  else
    return loop.refine_int8;
}

template <class S, class T, class O>
void Rows(const S* skip, const T* coarse, const Geometry& g, const StepWeights& w, const RowLoop& loop, O* out,
          bool avx512) {
  const std::vector<BilinearTap> rows = BilinearTaps(g.coarse_height, g.height);
  const std::vector<BilinearTap> cols = BilinearTaps(g.coarse_width, g.width);
  const int64_t coarse_row = g.coarse_width * w.channels, skip_row = g.width * w.inputs;
  at::parallel_for(0, g.n * g.height, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> blended(coarse_row), float32_row;
    std::vector<std::uint16_t> bfloat16_row;
    for (int64_t row = begin; row < end; ++row) {
      const BilinearTap& r = rows[row % g.height];
      const T* image = coarse + row / g.height * g.coarse_height * coarse_row;
      BlendRows(image + r.lo * coarse_row, image + r.hi * coarse_row, r.w_hi, coarse_row, blended.data(), avx512);
      const S* in = skip + row * skip_row;
      if constexpr (!std::is_same_v<O, float>) {
        RefineFor<O>(loop)(BFloat16Row(in, g.width, w, bfloat16_row), blended.data(), cols.data(), g.width, w,
                           out + row * g.width * w.channels);
      } else {
        float* logits = out + row * g.width * w.classes;
        if (loop.bfloat16)
          loop.bfloat16(BFloat16Row(in, g.width, w, bfloat16_row), blended.data(), cols.data(), g.width, w, logits);
        else
          loop.float32(Float32Row(in, skip_row, float32_row, avx512), blended.data(), cols.data(), g.width, w, logits);
      }
    }
  });
}

template <class S, class O>
void RowsOf(const S* skip, const torch::Tensor& coarse, const Geometry& g, const StepWeights& w, const RowLoop& loop,
            O* out, bool avx512) {
  if (coarse.scalar_type() == torch::kBFloat16)
    Rows(skip, reinterpret_cast<const std::uint16_t*>(coarse.data_ptr<at::BFloat16>()), g, w, loop, out, avx512);
  else
    Rows(skip, coarse.data_ptr<float>(), g, w, loop, out, avx512);
}

}  // namespace

bool ClassifiedUpStepTakesBFloat16(const torch::Tensor& skip, const torch::Tensor& coarse, int64_t classes,
                                   KernelRoute route) {
  const bool no_float32_map = (skip.is_quantized() || skip.scalar_type() == torch::kBFloat16) &&
                              coarse.scalar_type() == torch::kBFloat16;
  return TakesBFloat16(no_float32_map, coarse.size(1), classes, route);
}

namespace {

// The maps as the loops take them: channels-last; skip float32, bfloat16 or
// int8, coarse float32 or bfloat16 (other types converted to float32).
// `caller` names the function in the messages.
std::pair<torch::Tensor, torch::Tensor> LoopMaps(const torch::Tensor& skip_in, const torch::Tensor& coarse_in,
                                                 const torch::Tensor& skip_weight, const char* caller) {
  TORCH_CHECK(skip_in.dim() == 4 && coarse_in.dim() == 4 && skip_in.size(0) == coarse_in.size(0), caller,
              ": skip and coarse are [N, *, H, W] maps of one batch");
  TORCH_CHECK(skip_weight.size(1) == skip_in.size(1) && skip_weight.size(0) == coarse_in.size(1), caller,
              ": the skip weights do not match the maps' channels");
  const auto cl = at::MemoryFormat::ChannelsLast;
  torch::Tensor skip = skip_in.contiguous(cl);
  assert(!skip.is_quantized() || skip.q_zero_point() == 0);
  if (!skip.is_quantized() && skip.scalar_type() != torch::kFloat && skip.scalar_type() != torch::kBFloat16)
    skip = skip.to(torch::kFloat).contiguous(cl);
  torch::Tensor coarse = coarse_in.contiguous(cl);
  if (coarse.scalar_type() != torch::kFloat && coarse.scalar_type() != torch::kBFloat16)
    coarse = coarse.to(torch::kFloat).contiguous(cl);
  return {skip, coarse};
}

// The rows of the step into `out` (logits, or RefinedUpStep's map), for
// skip's type.
template <class O>
void RunRows(const torch::Tensor& skip, const torch::Tensor& coarse, const StepWeights& w, const RowLoop& loop, O* out,
             bool avx512) {
  const Geometry g{skip.size(0), skip.size(2), skip.size(3), coarse.size(2), coarse.size(3)};
  switch (skip.scalar_type()) {
    case torch::kQInt8:
      RowsOf(reinterpret_cast<const std::int8_t*>(skip.data_ptr<c10::qint8>()), coarse, g, w, loop, out, avx512);
      break;
    case torch::kQUInt8:
      RowsOf(reinterpret_cast<const std::uint8_t*>(skip.data_ptr<c10::quint8>()), coarse, g, w, loop, out, avx512);
      break;
    case torch::kBFloat16:
      RowsOf(reinterpret_cast<const std::uint16_t*>(skip.data_ptr<at::BFloat16>()), coarse, g, w, loop, out, avx512);
      break;
    default:
      RowsOf(skip.data_ptr<float>(), coarse, g, w, loop, out, avx512);
  }
}

float SkipScale(const torch::Tensor& skip) { return skip.is_quantized() ? static_cast<float>(skip.q_scale()) : 1.0f; }

}  // namespace

torch::Tensor ClassifiedUpStep(const torch::Tensor& skip_in, const torch::Tensor& skip_weight,
                               const torch::Tensor& coarse_in, const torch::Tensor& classifier_weight,
                               const torch::Tensor& classifier_bias, KernelRoute route) {
  RECORD_FUNCTION("agronav::ClassifiedUpStep", std::vector<c10::IValue>({skip_in, coarse_in}));
  TORCH_CHECK(classifier_weight.size(1) == coarse_in.size(1) && classifier_bias.numel() == classifier_weight.size(0),
              "ClassifiedUpStep: the classifier does not match the maps' channels");
  const auto [skip, coarse] = LoopMaps(skip_in, coarse_in, skip_weight, "ClassifiedUpStep");
  const int64_t channels = coarse.size(1), classes = classifier_weight.size(0);
  const bool bfloat16 = ClassifiedUpStepTakesBFloat16(skip, coarse, classes, route);
  const StepWeights w = WeightsOf(skip_weight, classifier_weight, classifier_bias, SkipScale(skip), bfloat16);
  torch::Tensor logits = torch::empty({skip.size(0), classes, skip.size(2), skip.size(3)},
                                      torch::dtype(torch::kFloat).memory_format(at::MemoryFormat::ChannelsLast));
  RunRows(skip, coarse, w, ChooseLoop(channels, classes, route, bfloat16), logits.data_ptr<float>(),
          UsesAvx512(route));
  return logits;
}

bool RefinedUpStepTakes(const torch::Tensor& skip, const torch::Tensor& coarse) {
  return ClassifiedUpStepTakesBFloat16(skip, coarse, 0, FastestRoute());
}

torch::Tensor RefinedUpStep(const torch::Tensor& skip_in, const torch::Tensor& skip_weight,
                            const torch::Tensor& coarse_in, float output_scale) {
  RECORD_FUNCTION("agronav::RefinedUpStep", std::vector<c10::IValue>({skip_in, coarse_in}));
  const auto [skip, coarse] = LoopMaps(skip_in, coarse_in, skip_weight, "RefinedUpStep");
  TORCH_CHECK(RefinedUpStepTakes(skip, coarse), "RefinedUpStep: maps or CPU it does not take (see RefinedUpStepTakes)");
  const int64_t channels = coarse.size(1);
  StepWeights w = WeightsOf(skip_weight, {}, {}, SkipScale(skip), true);
  const RowLoop loop = ChooseLoop(channels, 0, KernelRoute::kAvx512BFloat16, true);
  const std::vector<int64_t> sizes{skip.size(0), channels, skip.size(2), skip.size(3)};
  if (output_scale > 0) {
    w.output_inverse_scale = 1.0f / output_scale;
    torch::Tensor q = EmptyInt8(sizes, output_scale, true);
    RunRows(skip, coarse, w, loop, reinterpret_cast<std::uint8_t*>(q.data_ptr<c10::quint8>()), true);
    return q;
  }
  torch::Tensor x = torch::empty(sizes, torch::dtype(torch::kBFloat16).memory_format(at::MemoryFormat::ChannelsLast));
  RunRows(skip, coarse, w, loop, reinterpret_cast<std::uint16_t*>(x.data_ptr<at::BFloat16>()), true);
  return x;
}

}  // namespace agronav::nn

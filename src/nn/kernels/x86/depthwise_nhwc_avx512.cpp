#include "nn/kernels/x86/depthwise_nhwc_avx512.hpp"

#include <type_traits>

#include "nn/kernels/x86/avx512_lanes.hpp"

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

namespace agronav::nn::avx512 {
namespace {

AGRONAV_AVX512 inline __m512 Relu6(__m512 v) {
  return _mm512_min_ps(_mm512_max_ps(v, _mm512_setzero_ps()), _mm512_set1_ps(6.0f));
}
// In the order of Activate (and libtorch): hardswish is v * relu6(v + 3) / 6.
AGRONAV_AVX512 inline __m512 Activated16(__m512 v, Activation act) {
  const __m512 six = _mm512_set1_ps(6.0f);
  switch (act) {
    case Activation::kReLU: return _mm512_max_ps(v, _mm512_setzero_ps());
    case Activation::kReLU6: return Relu6(v);
    case Activation::kHardSwish: return _mm512_div_ps(_mm512_mul_ps(v, Relu6(_mm512_add_ps(v, _mm512_set1_ps(3.0f)))), six);
    case Activation::kHardSigmoid: return _mm512_div_ps(Relu6(_mm512_add_ps(v, _mm512_set1_ps(3.0f))), six);
    default: return v;
  }
}

// 16 channels at a time, their sums kept in registers over all taps (the
// portable loop sums in memory, one pass over C per tap; written as plain
// C++ with a channel block, GCC keeps the sums in memory too). Channels
// inside, pixels outside: each pixel's taps are read front to back. Pixels
// go in eights (WalkRow) where all their taps are inside the image, so that
// each weight load serves eight pixels; channel counts that are not a
// multiple of 16 are masked. (A 64-channel tile with the pixels inside
// measured no faster.) The pixel loops are unrolled by pragma: without it
// GCC 12 kept some of the bfloat16 loop's sums on the stack, a store per
// dot product.
//
// Output pixels ox .. ox + kPixels - 1 of one row; rows [ky_begin, ky_end)
// are inside the image. With kPixels > 1 every column tap must be inside too.
template <int kPixels, typename T>
AGRONAV_AVX512 inline void Pixels(const T* in, const float* taps, const float* bias, const DepthwiseGeometry& g,
                                  int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox, T* out) {
  const int64_t x0 = ox * g.stride - g.padding;
  const int64_t step = g.stride * g.c;  // from one output pixel's input to the next
  for (int64_t c0 = 0; c0 < g.c; c0 += 16) {
    const __mmask16 m = FirstLanes(g.c - c0);
    __m512 acc[kPixels];
#pragma GCC unroll 8
    for (int p = 0; p < kPixels; ++p) acc[p] = Load16(bias + c0, m);
    for (int64_t ky = ky_begin; ky < ky_end; ++ky) {
      const T* row = in + (y0 + ky * g.dilation) * g.w * g.c + c0;
      const float* tap = taps + ky * g.kw * g.c + c0;
      for (int64_t kx = 0; kx < g.kw; ++kx) {
        const int64_t ix = x0 + kx * g.dilation;
        if (kPixels == 1 && (ix < 0 || ix >= g.w)) continue;
        const __m512 w = Load16(tap + kx * g.c, m);
        const T* pixel = row + ix * g.c;
#pragma GCC unroll 8
        for (int p = 0; p < kPixels; ++p) acc[p] = _mm512_fmadd_ps(Load16(pixel + p * step, m), w, acc[p]);
      }
    }
#pragma GCC unroll 8
    for (int p = 0; p < kPixels; ++p) Store16(out + (ox + p) * g.c + c0, m, Activated16(acc[p], g.act));
  }
}

// Walks one output row: pixels in groups of kGroup (8) where all their taps
// are inside the image (each weight load serves the group), one at a time
// elsewhere. pixels(std::integral_constant<int, P>, y0, ky_begin, ky_end, ox)
// computes P pixels from ox on, with kernel rows [ky_begin, ky_end) inside.
template <class PixelGroup>
void WalkRow(const DepthwiseGeometry& g, int64_t oy, const PixelGroup& pixels) {
  constexpr int kGroup = 8;
  const int64_t y0 = oy * g.stride - g.padding;
  int64_t ky_begin = 0, ky_end = g.kh;
  while (ky_begin < ky_end && y0 + ky_begin * g.dilation < 0) ++ky_begin;
  while (ky_end > ky_begin && y0 + (ky_end - 1) * g.dilation >= g.h) --ky_end;
  auto inside = [&](int64_t ox) {
    const int64_t x0 = ox * g.stride - g.padding;
    return x0 >= 0 && x0 + (g.kw - 1) * g.dilation < g.w;
  };
  for (int64_t ox = 0; ox < g.wo;) {
    if (ox + kGroup <= g.wo && inside(ox) && inside(ox + kGroup - 1)) {
      pixels(std::integral_constant<int, kGroup>{}, y0, ky_begin, ky_end, ox);
      ox += kGroup;
    } else {
      pixels(std::integral_constant<int, 1>{}, y0, ky_begin, ky_end, ox);
      ox += 1;
    }
  }
}

template <int kPixels>
AGRONAV_AVX512_BF16 inline void PixelsBFloat16Dot(const std::uint16_t* in, const PairedTaps& t,
                                                  const DepthwiseGeometry& g, int64_t y0, int64_t ky_begin,
                                                  int64_t ky_end, int64_t ox, std::uint16_t* out) {
  const int64_t x0 = ox * g.stride - g.padding;
  const int64_t step = g.stride * g.c;  // from one output pixel's input to the next
  // Lanes 0-15 of the packed result are the even channels, 16-31 the odd
  // ones; this puts channel 2i at lane 2i and 2i + 1 at lane 2i + 1.
  alignas(64) static const std::uint16_t kInterleave[32] = {0, 16, 1, 17, 2,  18, 3,  19, 4,  20, 5,  21, 6,  22, 7,  23,
                                                            8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31};
  const __m512i interleave = _mm512_load_si512(kInterleave);
  for (int64_t c0 = 0; c0 < g.c; c0 += 32) {
    const __mmask32 m = FirstLanes32(g.c - c0);
    __m512 even[kPixels], odd[kPixels];
#pragma GCC unroll 8
    for (int p = 0; p < kPixels; ++p) {
      even[p] = _mm512_loadu_ps(t.bias_even.data() + c0 / 2);
      odd[p] = _mm512_loadu_ps(t.bias_odd.data() + c0 / 2);
    }
    for (int64_t ky = ky_begin; ky < ky_end; ++ky) {
      const std::uint16_t* row = in + (y0 + ky * g.dilation) * g.w * g.c + c0;
      const int64_t tap_row = ky * g.kw * t.stride + c0;
      for (int64_t kx = 0; kx < g.kw; ++kx) {
        const int64_t ix = x0 + kx * g.dilation;
        if (kPixels == 1 && (ix < 0 || ix >= g.w)) continue;
        const __m512bh we = (__m512bh)_mm512_loadu_si512(t.even.data() + tap_row + kx * t.stride);
        const __m512bh wo = (__m512bh)_mm512_loadu_si512(t.odd.data() + tap_row + kx * t.stride);
        const std::uint16_t* pixel = row + ix * g.c;
#pragma GCC unroll 8
        for (int p = 0; p < kPixels; ++p) {
          const __m512bh v = (__m512bh)_mm512_maskz_loadu_epi16(m, pixel + p * step);
          even[p] = _mm512_dpbf16_ps(even[p], v, we);
          odd[p] = _mm512_dpbf16_ps(odd[p], v, wo);
        }
      }
    }
#pragma GCC unroll 8
    for (int p = 0; p < kPixels; ++p) {
      const __m512i packed = (__m512i)_mm512_cvtne2ps_pbh(Activated16(odd[p], g.act), Activated16(even[p], g.act));
      _mm512_mask_storeu_epi16(out + (ox + p) * g.c + c0, m, _mm512_permutexvar_epi16(interleave, packed));
    }
  }
}

}  // namespace

void DepthwiseRow(const float* in, const float* taps, const float* bias, const DepthwiseGeometry& g, int64_t oy,
                  float* out) {
  WalkRow(g, oy, [&](auto group, int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox) {
    Pixels<decltype(group)::value>(in, taps, bias, g, y0, ky_begin, ky_end, ox, out);
  });
}

void DepthwiseRow(const std::uint16_t* in, const float* taps, const float* bias, const DepthwiseGeometry& g,
                  int64_t oy, std::uint16_t* out) {
  WalkRow(g, oy, [&](auto group, int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox) {
    Pixels<decltype(group)::value>(in, taps, bias, g, y0, ky_begin, ky_end, ox, out);
  });
}

PairedTaps PairTaps(const torch::Tensor& weight, const torch::Tensor& bias, int64_t c) {
  PairedTaps t;
  const int64_t taps = weight.size(2) * weight.size(3);
  t.stride = (c + 31) / 32 * 32;
  t.even.assign(taps * t.stride, 0);
  t.odd.assign(taps * t.stride, 0);
  t.bias_even.assign(t.stride / 2, 0.0f);
  t.bias_odd.assign(t.stride / 2, 0.0f);
  const torch::Tensor w = weight.to(torch::kBFloat16).reshape({c, taps}).contiguous();
  const auto* wp = reinterpret_cast<const std::uint16_t*>(w.data_ptr<at::BFloat16>());
  for (int64_t ch = 0; ch < c; ++ch)
    for (int64_t k = 0; k < taps; ++k) (ch % 2 ? t.odd : t.even)[k * t.stride + ch] = wp[ch * taps + k];
  if (bias.defined()) {
    const torch::Tensor b = bias.to(torch::kFloat).contiguous();
    for (int64_t ch = 0; ch < c; ++ch) (ch % 2 ? t.bias_odd : t.bias_even)[ch / 2] = b.data_ptr<float>()[ch];
  }
  return t;
}

void DepthwiseRowBFloat16(const std::uint16_t* in, const PairedTaps& t, const DepthwiseGeometry& g, int64_t oy,
                          std::uint16_t* out) {
  WalkRow(g, oy, [&](auto group, int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox) {
    PixelsBFloat16Dot<decltype(group)::value>(in, t, g, y0, ky_begin, ky_end, ox, out);
  });
}

}  // namespace agronav::nn::avx512

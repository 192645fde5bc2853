#include "nn/kernels/depthwise_nhwc.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/avx512_lanes.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

struct Geometry {
  int64_t h, w, c, kh, kw, ho, wo, stride, padding, dilation;
  Activation act;  // on the float32 sums, before any rounding
};

// The activations the loops apply themselves (the others run after them).
bool LoopActivates(Activation act) { return act != Activation::kSigmoid; }

// The activation over n sums, one loop per kind so that each vectorises.
// Inlined into each route's build: an out-of-line scalar helper called per
// element from the AVX2 loop ran 7x slower than the portable build (its SSE
// code after the loop's AVX: a state-transition stall on every call).
AGRONAV_LOOP_BODY void Activate(float* __restrict x, int64_t n, Activation act) {
  const auto each = [&](auto f) {
    for (int64_t i = 0; i < n; ++i) x[i] = f(x[i]);
  };
  switch (act) {
    case Activation::kReLU: return each([](float v) { return std::max(v, 0.0f); });
    case Activation::kReLU6: return each([](float v) { return std::min(std::max(v, 0.0f), 6.0f); });
    case Activation::kHardSwish:
      return each([](float v) { return v * std::min(std::max(v + 3.0f, 0.0f), 6.0f) / 6.0f; });
    case Activation::kHardSigmoid: return each([](float v) { return std::min(std::max(v + 3.0f, 0.0f), 6.0f) / 6.0f; });
    default: return;
  }
}

// acc[i] += w[i] * in[i] over the channels: one contiguous multiply-add per
// tap, of the plain row below (the portable and AVX2 routes).
AGRONAV_LOOP_BODY void MultiplyAdd(float* __restrict acc, const float* __restrict w, const float* __restrict in,
                                   int64_t channels) {
  for (int64_t i = 0; i < channels; ++i) acc[i] += w[i] * in[i];
}
AGRONAV_LOOP_BODY void MultiplyAdd(float* __restrict acc, const float* __restrict w, const std::uint16_t* __restrict in,
                                   int64_t channels) {
  for (int64_t i = 0; i < channels; ++i) acc[i] += w[i] * BFloat16ToFloat(in[i]);
}

// One output row of one batch item. Float32 output pixels are their own
// sums; bfloat16 ones are summed in `scratch` (C floats) and rounded once.
// (Eight channels at a time in registers over all taps, as the up step's
// plain loop does, measured slower here: the taps' walk once per eight
// channels.)
template <typename T>
struct PlainRow {
  static AGRONAV_LOOP_BODY void Run(const T* in, const float* taps, const float* bias, const Geometry& g, int64_t oy,
                                    T* out, float* scratch) {
    for (int64_t ox = 0; ox < g.wo; ++ox) {
      T* pixel = out + ox * g.c;
      float* acc = std::is_same_v<T, float> ? reinterpret_cast<float*>(pixel) : scratch;
      std::copy(bias, bias + g.c, acc);
      for (int64_t ky = 0; ky < g.kh; ++ky) {
        const int64_t iy = oy * g.stride - g.padding + ky * g.dilation;
        if (iy < 0 || iy >= g.h) continue;
        for (int64_t kx = 0; kx < g.kw; ++kx) {
          const int64_t ix = ox * g.stride - g.padding + kx * g.dilation;
          if (ix < 0 || ix >= g.w) continue;
          MultiplyAdd(acc, taps + (ky * g.kw + kx) * g.c, in + (iy * g.w + ix) * g.c, g.c);
        }
      }
      Activate(acc, g.c, g.act);
      if constexpr (!std::is_same_v<T, float>)
        for (int64_t i = 0; i < g.c; ++i) pixel[i] = FloatToBFloat16(acc[i]);
    }
  }
};

// The same row with AVX-512: 16 channels at a time, their sums kept in
// registers over all taps (the portable loop sums in memory, one pass over C
// per tap; written as plain C++ with a channel block, GCC keeps the sums in
// memory too). Channels inside, pixels outside: each pixel's taps are read
// front to back. Pixels go in eights (WalkRow) where all their taps are inside the
// image, so that each weight load serves eight pixels; channel counts that
// are not a multiple of 16 are masked. (A 64-channel tile with the pixels
// inside measured no faster.) The pixel loops are unrolled by pragma: without
// it GCC 12 kept some of the bfloat16 loop's sums on the stack, a store per
// dot product.
#if AGRONAV_X86_KERNELS
// GCC 12's false warning inside its intrinsics (see avx512_lanes.hpp).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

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

// Output pixels ox .. ox + kPixels - 1 of one row; rows [ky_begin, ky_end)
// are inside the image. With kPixels > 1 every column tap must be inside too.
template <int kPixels, typename T>
AGRONAV_AVX512 inline void PixelsAvx512(const T* in, const float* taps, const float* bias, const Geometry& g,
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
template <class Pixels>
void WalkRow(const Geometry& g, int64_t oy, const Pixels& pixels) {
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

// bfloat16 with the CPU's bfloat16 dot products (AVX512_BF16), which take
// bfloat16 inputs as they are: no widening of each input (two instructions
// per 16 values, the bound of the loop above). A dot product sums pairs of
// neighbouring lanes, which here are two channels; so each tap's weights come
// twice, once with the odd channels' lanes zeroed and once with the even
// ones', and two float32 sums, of the even and of the odd channels, take 32
// channels per input load. Products of bfloat16 numbers are exact in float32.

struct PairedTaps {
  std::vector<std::uint16_t> even, odd;  // [K*K][C rounded up to 32], bfloat16 bits
  std::vector<float> bias_even, bias_odd;  // [C rounded up to 32 / 2]
  int64_t stride = 0;                      // C rounded up to 32
};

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

template <int kPixels>
AGRONAV_AVX512_BF16 inline void PixelsBFloat16Dot(const std::uint16_t* in, const PairedTaps& t, const Geometry& g,
                                                  int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox,
                                                  std::uint16_t* out) {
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

#pragma GCC diagnostic pop
#endif  // AGRONAV_X86_KERNELS

}  // namespace

torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x_in, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation, Activation act,
                                KernelRoute route) {
  RECORD_FUNCTION("agronav::DepthwiseConvNhwc", std::vector<c10::IValue>({x_in}));
  TORCH_CHECK(x_in.dim() == 4 && weight.dim() == 4 && weight.size(1) == 1 && weight.size(0) == x_in.size(1),
              "DepthwiseConvNhwc: weight [C, 1, K, K] for input [N, C, H, W]");
  const bool bf16 = x_in.scalar_type() == torch::kBFloat16;
  TORCH_CHECK(bf16 || x_in.scalar_type() == torch::kFloat, "DepthwiseConvNhwc: float32 or bfloat16 input");
  const int64_t n = x_in.size(0), c = x_in.size(1), h = x_in.size(2), w = x_in.size(3);
  const int64_t kh = weight.size(2), kw = weight.size(3);
  const Geometry g{h, w, c, kh, kw, (h + 2 * padding - dilation * (kh - 1) - 1) / stride + 1,
                   (w + 2 * padding - dilation * (kw - 1) - 1) / stride + 1, stride, padding, dilation,
                   LoopActivates(act) ? act : Activation::kNone};
  // NHWC views: [N, H, W, C] contiguous (a copy only if x was not channels-last).
  const torch::Tensor x = x_in.permute({0, 2, 3, 1}).contiguous();
  torch::Tensor out = torch::empty({n, g.ho, g.wo, c}, x.options());
  const int64_t in_item = h * w * c, out_item = g.ho * g.wo * c;
  const bool avx512 = UsesAvx512(route);
#if AGRONAV_X86_KERNELS
  if (bf16 && route == KernelRoute::kAvx512BFloat16) {
    const PairedTaps paired = PairTaps(weight, bias, c);
    const auto* in = reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>());
    auto* dst = reinterpret_cast<std::uint16_t*>(out.data_ptr<at::BFloat16>());
    at::parallel_for(0, n * g.ho, 1, [&](int64_t begin, int64_t end) {
      for (int64_t row = begin; row < end; ++row) {
        const int64_t item = row / g.ho, oy = row % g.ho;
        std::uint16_t* out_row = dst + item * out_item + oy * g.wo * c;
        WalkRow(g, oy, [&](auto group, int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox) {
          PixelsBFloat16Dot<decltype(group)::value>(in + item * in_item, paired, g, y0, ky_begin, ky_end, ox, out_row);
        });
      }
    });
    const torch::Tensor y = out.permute({0, 3, 1, 2});
    return LoopActivates(act) ? y : Activate(y, act);
  }
#endif
  const torch::Tensor taps = weight.to(torch::kFloat).reshape({c, kh * kw}).t().contiguous();  // [K*K, C]
  const torch::Tensor b = bias.defined() ? bias.to(torch::kFloat).contiguous() : torch::zeros({c});
  const float* tp = taps.data_ptr<float>();
  const float* bp = b.data_ptr<float>();
  // One loop for both types; T is float or the raw bits of a bfloat16.
  auto run = [&](const auto* in, auto* dst) {
    const auto plain_row = RoutedLoop<PlainRow<std::remove_pointer_t<decltype(dst)>>>(route);
    at::parallel_for(0, n * g.ho, 1, [&](int64_t begin, int64_t end) {
      std::vector<float> acc(bf16 && !avx512 ? static_cast<size_t>(c) : 0);
      for (int64_t row = begin; row < end; ++row) {
        const int64_t item = row / g.ho, oy = row % g.ho;
        auto* out_row = dst + item * out_item + oy * g.wo * c;
#if AGRONAV_X86_KERNELS
        if (avx512) {
          WalkRow(g, oy, [&](auto group, int64_t y0, int64_t ky_begin, int64_t ky_end, int64_t ox) {
            PixelsAvx512<decltype(group)::value>(in + item * in_item, tp, bp, g, y0, ky_begin, ky_end, ox, out_row);
          });
          continue;
        }
#endif
        plain_row(in + item * in_item, tp, bp, g, oy, out_row, acc.data());
      }
    });
  };
  if (bf16)
    run(reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>()),
        reinterpret_cast<std::uint16_t*>(out.data_ptr<at::BFloat16>()));
  else
    run(x.data_ptr<float>(), out.data_ptr<float>());
  const torch::Tensor y = out.permute({0, 3, 1, 2});  // channels-last strides
  return LoopActivates(act) ? y : Activate(y, act);
}

}  // namespace agronav::nn

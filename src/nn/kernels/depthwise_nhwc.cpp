#include "nn/kernels/depthwise_nhwc.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/depthwise_geometry.hpp"
#include "nn/kernels/x86/depthwise_nhwc_avx512.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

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
// channels.) The AVX-512 rows: x86/depthwise_nhwc_avx512.cpp.
template <typename T>
struct PlainRow {
  static AGRONAV_LOOP_BODY void Run(const T* in, const float* taps, const float* bias, const DepthwiseGeometry& g,
                                    int64_t oy, T* out, float* scratch) {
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
  const DepthwiseGeometry g{h, w, c, kh, kw, (h + 2 * padding - dilation * (kh - 1) - 1) / stride + 1,
                   (w + 2 * padding - dilation * (kw - 1) - 1) / stride + 1, stride, padding, dilation,
                   LoopActivates(act) ? act : Activation::kNone};
  // NHWC views: [N, H, W, C] contiguous (a copy only if x was not channels-last).
  const torch::Tensor x = x_in.permute({0, 2, 3, 1}).contiguous();
  torch::Tensor out = torch::empty({n, g.ho, g.wo, c}, x.options());
  const int64_t in_item = h * w * c, out_item = g.ho * g.wo * c;
  const bool on_avx512 = UsesAvx512(route);
#if AGRONAV_X86_KERNELS
  if (bf16 && route == KernelRoute::kAvx512BFloat16) {
    const avx512::PairedTaps paired = avx512::PairTaps(weight, bias, c);
    const auto* in = reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>());
    auto* dst = reinterpret_cast<std::uint16_t*>(out.data_ptr<at::BFloat16>());
    at::parallel_for(0, n * g.ho, 1, [&](int64_t begin, int64_t end) {
      for (int64_t row = begin; row < end; ++row) {
        const int64_t item = row / g.ho, oy = row % g.ho;
        std::uint16_t* out_row = dst + item * out_item + oy * g.wo * c;
        avx512::DepthwiseRowBFloat16(in + item * in_item, paired, g, oy, out_row);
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
      std::vector<float> acc(bf16 && !on_avx512 ? static_cast<size_t>(c) : 0);
      for (int64_t row = begin; row < end; ++row) {
        const int64_t item = row / g.ho, oy = row % g.ho;
        auto* out_row = dst + item * out_item + oy * g.wo * c;
#if AGRONAV_X86_KERNELS
        if (on_avx512) {
          avx512::DepthwiseRow(in + item * in_item, tp, bp, g, oy, out_row);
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

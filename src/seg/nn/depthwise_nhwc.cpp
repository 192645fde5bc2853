#include "depthwise_nhwc.hpp"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "bfloat16_bits.hpp"

namespace agronav::nn {
namespace {

struct Geometry {
  int64_t h, w, c, kh, kw, ho, wo, stride, padding, dilation;
};

// acc[i] += w[i] * in[i] over the channels: one contiguous multiply-add per
// tap. Built for AVX2 and the baseline, picked at run time (an AVX-512 build
// measured slower here: the loop waits on memory, not on arithmetic).
__attribute__((target_clones("avx2,fma", "default"))) void MultiplyAdd(float* __restrict acc, const float* __restrict w,
                                                                    const float* __restrict in, int64_t channels) {
  for (int64_t i = 0; i < channels; ++i) acc[i] += w[i] * in[i];
}
__attribute__((target_clones("avx2,fma", "default"))) void MultiplyAdd(float* __restrict acc, const float* __restrict w,
                                                                    const std::uint16_t* __restrict in,
                                                                    int64_t channels) {
  for (int64_t i = 0; i < channels; ++i) acc[i] += w[i] * BFloat16ToFloat(in[i]);
}

// One output row of one batch item. Float32 output pixels are their own
// sums; bfloat16 ones are summed in `scratch` (C floats) and rounded once.
template <typename T>
void Row(const T* in, const float* taps, const float* bias, const Geometry& g, int64_t oy, T* out, float* scratch) {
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
    if constexpr (!std::is_same_v<T, float>)
      for (int64_t i = 0; i < g.c; ++i) pixel[i] = FloatToBFloat16(acc[i]);
  }
}

}  // namespace

torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x_in, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation) {
  TORCH_CHECK(x_in.dim() == 4 && weight.dim() == 4 && weight.size(1) == 1 && weight.size(0) == x_in.size(1),
              "DepthwiseConvNhwc: weight [C, 1, K, K] for input [N, C, H, W]");
  const bool bf16 = x_in.scalar_type() == torch::kBFloat16;
  TORCH_CHECK(bf16 || x_in.scalar_type() == torch::kFloat, "DepthwiseConvNhwc: float32 or bfloat16 input");
  const int64_t n = x_in.size(0), c = x_in.size(1), h = x_in.size(2), w = x_in.size(3);
  const int64_t kh = weight.size(2), kw = weight.size(3);
  const Geometry g{h, w, c, kh, kw, (h + 2 * padding - dilation * (kh - 1) - 1) / stride + 1,
                   (w + 2 * padding - dilation * (kw - 1) - 1) / stride + 1, stride, padding, dilation};
  // NHWC views: [N, H, W, C] contiguous (a copy only if x was not channels-last).
  const torch::Tensor x = x_in.permute({0, 2, 3, 1}).contiguous();
  const torch::Tensor taps = weight.to(torch::kFloat).reshape({c, kh * kw}).t().contiguous();  // [K*K, C]
  const torch::Tensor b = bias.defined() ? bias.to(torch::kFloat).contiguous() : torch::zeros({c});
  torch::Tensor out = torch::empty({n, g.ho, g.wo, c}, x.options());
  const float* tp = taps.data_ptr<float>();
  const float* bp = b.data_ptr<float>();
  const int64_t in_item = h * w * c, out_item = g.ho * g.wo * c;
  // One loop for both types; T is float or the raw bits of a bfloat16.
  auto run = [&](const auto* in, auto* dst) {
    at::parallel_for(0, n * g.ho, 1, [&](int64_t begin, int64_t end) {
      std::vector<float> acc(bf16 ? static_cast<size_t>(c) : 0);
      for (int64_t row = begin; row < end; ++row) {
        const int64_t item = row / g.ho, oy = row % g.ho;
        Row(in + item * in_item, tp, bp, g, oy, dst + item * out_item + oy * g.wo * c, acc.data());
      }
    });
  };
  if (bf16)
    run(reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>()),
        reinterpret_cast<std::uint16_t*>(out.data_ptr<at::BFloat16>()));
  else
    run(x.data_ptr<float>(), out.data_ptr<float>());
  return out.permute({0, 3, 1, 2});  // channels-last strides
}

}  // namespace agronav::nn

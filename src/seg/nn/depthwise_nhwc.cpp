#include "depthwise_nhwc.hpp"

#include <ATen/Parallel.h>

#include <vector>

namespace agronav::nn {
namespace {

// acc[c] += w[c] * in[c]; built for AVX2 and for the baseline, picked at run time.
__attribute__((target_clones("avx2,fma", "default"))) void MultiplyAdd(float* __restrict acc, const float* __restrict w,
                                                                    const float* __restrict in, int64_t channels) {
  for (int64_t c = 0; c < channels; ++c) acc[c] += w[c] * in[c];
}

}  // namespace

torch::Tensor DepthwiseConvNhwc(const torch::Tensor& x_in, const torch::Tensor& weight, const torch::Tensor& bias,
                                int64_t stride, int64_t padding, int64_t dilation) {
  TORCH_CHECK(x_in.dim() == 4 && weight.dim() == 4 && weight.size(1) == 1 && weight.size(0) == x_in.size(1),
              "DepthwiseConvNhwc: weight [C, 1, K, K] for input [N, C, H, W]");
  const int64_t n = x_in.size(0), c = x_in.size(1), h = x_in.size(2), w = x_in.size(3);
  const int64_t kh = weight.size(2), kw = weight.size(3);
  const int64_t ho = (h + 2 * padding - dilation * (kh - 1) - 1) / stride + 1;
  const int64_t wo = (w + 2 * padding - dilation * (kw - 1) - 1) / stride + 1;
  // NHWC views: [N, H, W, C] contiguous (a copy only if x was not channels-last).
  const torch::Tensor x = x_in.to(torch::kFloat).permute({0, 2, 3, 1}).contiguous();
  const torch::Tensor taps = weight.to(torch::kFloat).reshape({c, kh * kw}).t().contiguous();  // [K*K, C]
  const torch::Tensor b = bias.defined() ? bias.to(torch::kFloat).contiguous() : torch::zeros({c});
  torch::Tensor out = torch::empty({n, ho, wo, c});
  const float* xp = x.data_ptr<float>();
  const float* tp = taps.data_ptr<float>();
  const float* bp = b.data_ptr<float>();
  float* op = out.data_ptr<float>();
  at::parallel_for(0, n * ho, 1, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const int64_t batch = row / ho, oy = row % ho;
      for (int64_t ox = 0; ox < wo; ++ox) {
        float* acc = op + ((batch * ho + oy) * wo + ox) * c;
        std::copy(bp, bp + c, acc);
        for (int64_t ky = 0; ky < kh; ++ky) {
          const int64_t iy = oy * stride - padding + ky * dilation;
          if (iy < 0 || iy >= h) continue;
          for (int64_t kx = 0; kx < kw; ++kx) {
            const int64_t ix = ox * stride - padding + kx * dilation;
            if (ix < 0 || ix >= w) continue;
            MultiplyAdd(acc, tp + (ky * kw + kx) * c, xp + ((batch * h + iy) * w + ix) * c, c);
          }
        }
      }
    }
  });
  return out.permute({0, 3, 1, 2});  // channels-last strides
}

}  // namespace agronav::nn

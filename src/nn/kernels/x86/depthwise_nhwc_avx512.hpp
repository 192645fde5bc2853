// Internal: depthwise_nhwc.cpp's AVX-512 rows. Built on x86 only; call only
// on a route that UsesAvx512 (kernel_route.hpp), the bfloat16 dot products
// only on kAvx512BFloat16.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "nn/kernels/depthwise_geometry.hpp"

namespace agronav::nn::avx512 {

// Output row oy of one batch item (in: its NHWC input, out: its output row),
// float32 or bfloat16 bits; taps [K*K][C] and bias [C] in float32; the sums
// in float32, activated as g.act says.
void DepthwiseRow(const float* in, const float* taps, const float* bias, const DepthwiseGeometry& g, int64_t oy,
                  float* out);
void DepthwiseRow(const std::uint16_t* in, const float* taps, const float* bias, const DepthwiseGeometry& g,
                  int64_t oy, std::uint16_t* out);

// bfloat16 with the CPU's bfloat16 dot products (AVX512_BF16), which take
// bfloat16 inputs as they are: no widening of each input (two instructions
// per 16 values, the bound of DepthwiseRow's loop). A dot product sums pairs of
// neighbouring lanes, which here are two channels; so each tap's weights come
// twice, once with the odd channels' lanes zeroed and once with the even
// ones', and two float32 sums, of the even and of the odd channels, take 32
// channels per input load. Products of bfloat16 numbers are exact in float32.
struct PairedTaps {
  std::vector<std::uint16_t> even, odd;  // [K*K][C rounded up to 32], bfloat16 bits
  std::vector<float> bias_even, bias_odd;  // [C rounded up to 32 / 2]
  int64_t stride = 0;                      // C rounded up to 32
};

// The taps of weight [C, 1, K, K], rounded to bfloat16, and of bias (may be
// undefined) so paired.
PairedTaps PairTaps(const torch::Tensor& weight, const torch::Tensor& bias, int64_t c);

// The row as DepthwiseRow, bfloat16 in and out, with those dot products.
void DepthwiseRowBFloat16(const std::uint16_t* in, const PairedTaps& t, const DepthwiseGeometry& g, int64_t oy,
                          std::uint16_t* out);

}  // namespace agronav::nn::avx512

// Internal: argmax_of_resized.cpp's AVX-512 loop. Built on x86 only; call
// only on a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

#include "nn/kernels/padded_taps.hpp"

namespace agronav::nn::avx512 {

// A source row (`source_width` pixels of `classes` values) resized along the
// width, planar: out[k * width + x], through `plane` (classes x
// source_width). The planar copy by gathers of 16, and the taps of a block
// of 16 outputs within 16 source samples as one load and a permute each
// (GCC made the portable loop's gathers scalar loads: 40% of the pass).
void ResizeRow(const float* row, int64_t classes, int64_t source_width, const PaddedTaps& cols, float* plane,
               float* out);

}  // namespace agronav::nn::avx512

// Internal: classified_up_step.cpp's AVX-512 loops. Built on x86 only; call
// only on a route that UsesAvx512 (kernel_route.hpp), those with bfloat16
// products only on kAvx512BFloat16.
#pragma once

#include <cstdint>

#include "nn/kernels/classified_up_step_rows.hpp"

namespace agronav::nn::avx512 {

// The row loop for C channels (a multiple of 16 up to 128; of 32 for
// bfloat16 products) and K classes (at most 16; 0: the refines): float32
// products (the float32 loop set), else bfloat16 ones (the bfloat16 loop,
// or both refines where K is 0). Each pixel's C values stay in registers
// between the skip convolution and the classifier, two pixels sharing each
// weight load.
RowLoop UpStepRowLoop(int64_t channels, int64_t classes, bool bfloat16_products);

// out = (1 - wy) top + wy bottom as float32; top, bottom float32 or bfloat16 bits.
void BlendRows(const float* top, const float* bottom, float wy, int64_t count, float* out);
void BlendRows(const std::uint16_t* top, const std::uint16_t* bottom, float wy, int64_t count, float* out);

// A row of bfloat16 bits or int8 integers as float32.
void ToFloat(const std::uint16_t* in, int64_t count, float* out);
void ToFloat(const std::int8_t* in, int64_t count, float* out);
void ToFloat(const std::uint8_t* in, int64_t count, float* out);

// A row as bfloat16 with the CPU's conversion (exact for int8 and bfloat16
// values; float32 rounded to the nearest even).
void ToBFloat16(const float* in, int64_t count, std::uint16_t* out);
void ToBFloat16(const std::uint16_t* in, int64_t count, std::uint16_t* out);
void ToBFloat16(const std::int8_t* in, int64_t count, std::uint16_t* out);
void ToBFloat16(const std::uint8_t* in, int64_t count, std::uint16_t* out);

}  // namespace agronav::nn::avx512

// Internal: channel_mean.cpp's AVX-512 loop. Built on x86 only; call only on
// a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

namespace agronav::nn::avx512 {

// sum[c] += pixels [0, count) of x (channels-last), channel c, 128 channels
// at a time (eight vectors of sums in registers): each pixel's channels are
// read front to back, as they lie in memory. x: float32, bfloat16 bits or
// an int8 map's integers.
void AddPixels(const float* x, int64_t count, int64_t channels, float* sum);
void AddPixels(const std::uint16_t* x, int64_t count, int64_t channels, float* sum);
void AddPixels(const std::int8_t* x, int64_t count, int64_t channels, float* sum);
void AddPixels(const std::uint8_t* x, int64_t count, int64_t channels, float* sum);

}  // namespace agronav::nn::avx512

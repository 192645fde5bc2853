// Internal: quantized_map.cpp's AVX-512 loop. Built on x86 only; call only on
// a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

namespace agronav::nn::avx512 {

// q[i] = round(x[i] * inverse_scale) to the nearest even, saturating to
// int8, for i in [begin, end), 16 values a step (the portable loop, in SSE2
// on plain x86-64, took 0.66 ms for a 640x360 input on 2 threads). x:
// float32 or bfloat16 bits.
void Round(const float* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale);
void Round(const std::uint16_t* x, std::int8_t* q, int64_t begin, int64_t end, float inverse_scale);

}  // namespace agronav::nn::avx512

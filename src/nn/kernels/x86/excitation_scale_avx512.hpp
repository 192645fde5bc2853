// Internal: excitation_scale.cpp's AVX-512 loop. Built on x86 only; call
// only on a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

namespace agronav::nn::avx512 {

// The dot product of a and b (n values each: float32 or bfloat16 bits), 16
// products a step (the portable loop took 20 us for 576 -> 144 -> 576).
float Dot(const float* a, const float* b, int64_t n);
float Dot(const float* a, const std::uint16_t* b, int64_t n);
float Dot(const std::uint16_t* a, const float* b, int64_t n);
float Dot(const std::uint16_t* a, const std::uint16_t* b, int64_t n);

}  // namespace agronav::nn::avx512

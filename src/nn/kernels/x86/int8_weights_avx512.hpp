// Internal: int8_weights.cpp's AVX-512 loop. Built on x86 only; call only on
// a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

namespace agronav::nn::avx512 {

// q[i] = round(w[i] * s[i] / scale) to the nearest even, saturating at
// +-127, 16 weights a step (the scalar loop took about 0.5 ms a frame for
// MobileNetV3-Small's nine squeeze-and-excitation projections). w: float32
// or bfloat16 bits.
void RoundScaled(const float* w, const float* s, float scale, int64_t in, std::int8_t* q);
void RoundScaled(const std::uint16_t* w, const float* s, float scale, int64_t in, std::int8_t* q);

}  // namespace agronav::nn::avx512

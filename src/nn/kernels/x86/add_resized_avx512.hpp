// Internal: add_resized.cpp's AVX-512 loops. Built on x86 only; call only on
// a route that UsesAvx512 (kernel_route.hpp).
#pragma once

#include <cstdint>

namespace agronav::nn::avx512 {

// One output pixel's channels: v, the bilinear blend of the four source
// pixels a, b (top row), c, d (bottom row) with weights wy, wx as libtorch
// weights them, goes into out: max(out + v, floor) (BlendAdded) or out * v
// (BlendMultiplied). float32, or bfloat16 bits (32 channels a load).
void BlendAdded(float* out, const float* a, const float* b, const float* c, const float* d, float wy, float wx,
                float floor, int64_t channels);
void BlendAdded(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                const std::uint16_t* d, float wy, float wx, float floor, int64_t channels);
void BlendMultiplied(float* out, const float* a, const float* b, const float* c, const float* d, float wy, float wx,
                     float floor, int64_t channels);
void BlendMultiplied(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                     const std::uint16_t* d, float wy, float wx, float floor, int64_t channels);

}  // namespace agronav::nn::avx512

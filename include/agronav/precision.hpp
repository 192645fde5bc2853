// The arithmetic of network inference. bf16 (bfloat16: float32's exponent,
// 8 bits of mantissa) runs the convolutions on the CPU's bfloat16 units
// (AVX-512 BF16, AMX) where it has them: 2-5x faster convolutions for about
// three significant digits. Training always runs in float32, and so do the
// Hough voting and the decoding.
#pragma once

#include <string>

namespace agronav {

enum class Precision { kFloat32, kBFloat16 };

std::string ToString(Precision precision);          // "fp32" | "bf16"
Precision ParsePrecision(const std::string& name);  // throws ConfigError

// Whether this CPU computes bfloat16 in hardware (AVX-512 BF16 or AMX-BF16).
// Without it, bf16 still gives the same kind of result, emulated and slow.
bool CpuHasBFloat16();

// libtorch 1.13 runs its element-wise kernels at AVX2 even on AVX-512 CPUs
// (AVX-512 lowers the clock of older ones). On CPUs with bfloat16 units that
// cost is gone: measured here, the MobileNetV2 line network runs 14% faster
// in fp32 and 25% in bf16 with them. Opts in on such CPUs unless the user
// set ATEN_CPU_CAPABILITY. Takes effect only before the first tensor operation.
void PreferAvx512Kernels();

}  // namespace agronav

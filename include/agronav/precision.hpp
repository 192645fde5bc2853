// The arithmetic of network inference. bf16 (bfloat16: float32's exponent,
// 8 bits of mantissa) runs the convolutions on the CPU's bfloat16 units
// (AVX-512 BF16, AMX) where it has them: 2-5x faster convolutions for about
// three significant digits. Training always runs in float32, and so do the
// Hough voting and the decoding.
#pragma once

#include <string>

namespace agronav {

// int8: the calibrated layers of a segmentation network (MobileNetV3's, see
// `agronav quantize`) on 8-bit integers with int32 sums (AVX-512 VNNI: 4x the
// multiply-adds of float32 per instruction); the rest of the network, and
// the line network, as bf16 where the CPU has bfloat16 units, else fp32.
enum class Precision { kFloat32, kBFloat16, kInt8 };

std::string ToString(Precision precision);          // "fp32" | "bf16" | "int8"
Precision ParsePrecision(const std::string& name);  // throws ConfigError

// What a network's float layers compute in: int8 -> bf16 or fp32 (above).
Precision FloatPrecision(Precision precision);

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

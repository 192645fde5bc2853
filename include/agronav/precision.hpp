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

// The precision to run when `requested` is asked for: bf16 on a CPU without
// bfloat16 units would be emulated, 50-100x slower than fp32, so it becomes
// fp32; else `requested`. int8 stays int8: without int8 dot products (VNNI)
// oneDNN's older int8 kernels halve signed weights to 7 bits (about 1% off,
// measured) and are no faster, so there the calibrated layers run as
// FloatPrecision(int8) (PrepareForInference), the calibration still
// required. `notice` (when given) says either in one line.
Precision PrecisionThisCpuRuns(Precision requested, std::string* notice = nullptr);

// Whether the route in use (cpu_isa.hpp) computes bfloat16 in hardware
// (AVX-512 BF16 or AMX-BF16). Without it, bf16 still gives the same kind of
// result, emulated and slow.
bool CpuHasBFloat16();

// Whether the route in use computes int8 products with VNNI dot products
// (AVX-512 VNNI or AMX-INT8, on the AVX-512 route).
bool CpuHasInt8DotProducts();

}  // namespace agronav

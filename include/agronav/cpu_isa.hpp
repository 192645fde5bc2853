// Which instruction set the kernels use, and one switch to force a lower
// one, so that an AVX-512 machine also runs (tests and benchmarks) the route
// an AVX2-only robot takes:
//
//   AGRONAV_ISA=avx2 agronav bench pipeline     # portable | avx2 | avx512
//
// The switch limits this project's kernels (their AVX-512 loops, bfloat16
// units) and, through ConfigureCpuIsa() at start-up, libtorch's element-wise
// kernels (ATEN_CPU_CAPABILITY) and oneDNN's convolutions (ONEDNN_MAX_CPU_ISA).
// A level the CPU lacks is never used: the active ISA is the lower of the two.
#pragma once

#include <string>

namespace agronav {

enum class Isa { kPortable, kAvx2, kAvx512 };
std::string ToString(Isa isa);          // "portable" | "avx2" | "avx512"
Isa ParseIsa(const std::string& name);  // throws ConfigError

// The best this CPU has: avx512 (F, BW, VL), avx2 (with FMA), else portable
// (any other x86, and every ARM CPU).
Isa CpuIsa();
// CpuIsa() limited by AGRONAV_ISA (an unknown value is a ConfigError when
// ConfigureCpuIsa() reads it, and ignored with a warning here).
Isa ActiveIsa();
// Whether the CPU has bfloat16 units (AVX-512 BF16 or AMX), whatever the
// route; CpuHasBFloat16() (precision.hpp) says whether the route uses them.
bool CpuHasBFloat16Units();
// Whether it has int8 dot-product units (AVX-512 VNNI or AMX-INT8), whatever
// the route; CpuHasInt8DotProducts() (precision.hpp): whether the route uses them.
bool CpuHasInt8DotProductUnits();
// The CPU's model name (/proc/cpuinfo), e.g. "AMD EPYC 9B14"; "unknown" elsewhere.
std::string CpuModelName();
// One line for speed reports: the CPU, its ISA and the route taken.
std::string IsaReport();

// Process-wide, before the first tensor operation: checks AGRONAV_ISA and
// passes the active level to libtorch and oneDNN (unless the user set their
// own variables). On CPUs with bfloat16 units at avx512 it also opts into
// libtorch's AVX-512 element-wise kernels (1.13 keeps them opt-in; measured
// here, the MobileNetV2 line network ran 14% faster in fp32 and 25% in bf16).
void ConfigureCpuIsa();

}  // namespace agronav

#include "agronav/precision.hpp"

#include <cstdlib>

#include "agronav/error.hpp"

namespace agronav {

std::string ToString(Precision precision) { return precision == Precision::kBFloat16 ? "bf16" : "fp32"; }

Precision ParsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "bf16") return Precision::kBFloat16;
  throw ConfigError("precision '" + name + "': must be fp32 or bf16");
}

bool CpuHasBFloat16() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512bf16") || __builtin_cpu_supports("amx-bf16");
#else
  return false;
#endif
}

void PreferAvx512Kernels() {
  // setenv's last argument 0 keeps a value the user set.
  if (CpuHasBFloat16()) setenv("ATEN_CPU_CAPABILITY", "avx512", 0);
}

}  // namespace agronav

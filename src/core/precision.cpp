#include "agronav/precision.hpp"

#include <cstdlib>

#include "agronav/error.hpp"

namespace agronav {

std::string ToString(Precision precision) {
  switch (precision) {
    case Precision::kFloat32: return "fp32";
    case Precision::kBFloat16: return "bf16";
    case Precision::kInt8: return "int8";
  }
  return "?";
}

Precision ParsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "bf16") return Precision::kBFloat16;
  if (name == "int8") return Precision::kInt8;
  throw ConfigError("precision '" + name + "': must be fp32, bf16 or int8");
}

Precision FloatPrecision(Precision precision) {
  if (precision != Precision::kInt8) return precision;
  return CpuHasBFloat16() ? Precision::kBFloat16 : Precision::kFloat32;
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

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

std::string PreferAvx512Kernels() {
  if (const char* set = std::getenv("ATEN_CPU_CAPABILITY")) return set;
  if (!CpuHasBFloat16()) return "";
  setenv("ATEN_CPU_CAPABILITY", "avx512", 0);
  return "avx512";
}

}  // namespace agronav

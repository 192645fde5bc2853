#include "agronav/cpu_isa.hpp"

#if defined(__x86_64__)
#include <cpuid.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "agronav/error.hpp"
#include "agronav/precision.hpp"

namespace agronav {
namespace {

// The value of AGRONAV_ISA, or nothing when unset.
const char* IsaVariable() {
  const char* value = std::getenv("AGRONAV_ISA");
  return value && *value ? value : nullptr;
}

}  // namespace

std::string ToString(Isa isa) {
  switch (isa) {
    case Isa::kPortable: return "portable";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

Isa ParseIsa(const std::string& name) {
  if (name == "portable") return Isa::kPortable;
  if (name == "avx2") return Isa::kAvx2;
  if (name == "avx512") return Isa::kAvx512;
  throw ConfigError("AGRONAV_ISA = '" + name + "': must be portable, avx2 or avx512");
}

Isa CpuIsa() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const Isa isa = [] {
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl"))
      return Isa::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::kAvx2;
    return Isa::kPortable;
  }();
  return isa;
#else
  return Isa::kPortable;
#endif
}

Isa ActiveIsa() {
  static const Isa isa = [] {
    const char* value = IsaVariable();
    if (!value) return CpuIsa();
    try {
      const Isa limit = ParseIsa(value);
      return std::min(limit, CpuIsa());
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "agronav: warning: %s; using the CPU's %s\n", e.what(), ToString(CpuIsa()).c_str());
      return CpuIsa();
    }
  }();
  return isa;
}

std::string CpuModelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 || line.rfind("Model", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos && colon + 2 <= line.size()) return line.substr(colon + 2);
    }
  return "unknown";
}

#if defined(__x86_64__) && defined(__GNUC__)
namespace {
// An AMX unit by hand (CPUID leaf 7 EDX: bit 22 BF16, 25 INT8; the tile
// state enabled by the OS in XCR0 bits 17-18): clang 14's
// __builtin_cpu_supports knows no AMX.
constexpr int kAmxBf16Bit = 22, kAmxInt8Bit = 25;
bool CpuHasAmx(int edx_bit) {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c >> 27 & 1)) return false;  // OSXSAVE
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d) || !(d >> edx_bit & 1)) return false;
  unsigned xcr0_low = 0, xcr0_high = 0;
  __asm__("xgetbv" : "=a"(xcr0_low), "=d"(xcr0_high) : "c"(0));
  return (xcr0_low & 0x60000u) == 0x60000u;
}
}  // namespace
#endif

bool CpuHasBFloat16Units() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512bf16") || CpuHasAmx(kAmxBf16Bit);
#else
  return false;
#endif
}

bool CpuHasInt8DotProductUnits() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512vnni") || CpuHasAmx(kAmxInt8Bit);
#else
  return false;
#endif
}

std::string IsaReport() {
  std::string report = "CPU " + CpuModelName() + ", ISA " + ToString(CpuIsa());
  report += std::string(CpuHasBFloat16Units() ? " with" : " without") + " bfloat16 units";
  report += "; route " + ToString(ActiveIsa());
  if (IsaVariable()) report += std::string(" (AGRONAV_ISA=") + IsaVariable() + ")";
  return report;
}

void ConfigureCpuIsa() {
  if (const char* value = IsaVariable()) ParseIsa(value);  // a typo stops the program, naming the variable
  const Isa isa = ActiveIsa();
  // setenv's last argument 0 keeps a value the user set.
  if (isa == Isa::kAvx512) {
    if (CpuHasBFloat16()) setenv("ATEN_CPU_CAPABILITY", "avx512", 0);
  } else {
    setenv("ATEN_CPU_CAPABILITY", isa == Isa::kAvx2 ? "avx2" : "default", 0);
    setenv("ONEDNN_MAX_CPU_ISA", isa == Isa::kAvx2 ? "AVX2" : "SSE41", 0);
    setenv("DNNL_MAX_CPU_ISA", isa == Isa::kAvx2 ? "AVX2" : "SSE41", 0);
  }
}

}  // namespace agronav

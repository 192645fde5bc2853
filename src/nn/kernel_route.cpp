#include "nn/kernel_route.hpp"

#include "agronav/cpu_isa.hpp"

namespace agronav::nn {

std::string ToString(KernelRoute route) {
  switch (route) {
    case KernelRoute::kPortable: return "portable";
    case KernelRoute::kAvx2: return "avx2";
    case KernelRoute::kAvx512: return "avx512";
    case KernelRoute::kAvx512BFloat16: return "avx512_bf16";
  }
  return "?";
}

std::vector<KernelRoute> AllKernelRoutes() {
  return {KernelRoute::kPortable, KernelRoute::kAvx2, KernelRoute::kAvx512, KernelRoute::kAvx512BFloat16};
}

KernelRoute FastestRoute() {
  switch (ActiveIsa()) {
    case Isa::kAvx512: return CpuHasBFloat16Units() ? KernelRoute::kAvx512BFloat16 : KernelRoute::kAvx512;
    case Isa::kAvx2: return KernelRoute::kAvx2;
    case Isa::kPortable: break;
  }
  return KernelRoute::kPortable;
}

bool CanRun(KernelRoute route, std::string* why_not) {
  auto refuse = [&](const char* reason) {
    if (why_not) *why_not = reason;
    return false;
  };
  const Isa cpu = CpuIsa();
  switch (route) {
    case KernelRoute::kPortable: return true;
    case KernelRoute::kAvx2: return cpu >= Isa::kAvx2 || refuse("the CPU has no AVX2 and FMA");
    case KernelRoute::kAvx512: return cpu >= Isa::kAvx512 || refuse("the CPU has no AVX-512 (F, BW, VL)");
    case KernelRoute::kAvx512BFloat16:
      if (cpu < Isa::kAvx512) return refuse("the CPU has no AVX-512 (F, BW, VL)");
      return CpuHasBFloat16Units() || refuse("the CPU has no AVX-512 BF16 units");
  }
  return false;
}

}  // namespace agronav::nn

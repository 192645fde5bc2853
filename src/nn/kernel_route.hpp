// Internal: the route a hand-written inference kernel takes. Each kernel
// takes it as an argument, by default the fastest that the active ISA
// (AGRONAV_ISA, cpu_isa.hpp) allows, so that the tests run every route this
// CPU can execute, on one machine, against the portable one.
#pragma once

#include <string>
#include <vector>

// Whether this build has the x86 routes (AVX2, AVX-512); guards their code.
#if defined(__x86_64__) && defined(__GNUC__)
#define AGRONAV_X86_KERNELS 1
#else
#define AGRONAV_X86_KERNELS 0
#endif

namespace agronav::nn {

// kPortable: plain C++ (the compiler's baseline: SSE2 on x86, NEON on
// aarch64); kAvx2: the same loops built for AVX2 and FMA; kAvx512: the
// AVX-512 intrinsics; kAvx512BFloat16: those and the AVX-512 BF16 dot
// products where a kernel has them.
enum class KernelRoute { kPortable, kAvx2, kAvx512, kAvx512BFloat16 };

std::string ToString(KernelRoute route);
std::vector<KernelRoute> AllKernelRoutes();

// The fastest route of the active ISA.
KernelRoute FastestRoute();

// Whether this build on this CPU can run `route`; if not, `why_not` says why.
bool CanRun(KernelRoute route, std::string* why_not = nullptr);

inline bool UsesAvx512(KernelRoute route) { return route >= KernelRoute::kAvx512; }

}  // namespace agronav::nn

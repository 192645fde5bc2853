// Internal: a plain loop that the compiler vectorises, built once for each
// x86 route and run on the one asked for. GCC's target_clones would pick by
// the CPU alone, so that AGRONAV_ISA=avx2 on an AVX-512 machine would still
// time AVX-512 code; here the route is the caller's. Elsewhere (aarch64)
// there is one build, the target's own (NEON is in its baseline).
//
//   struct Clamp { static AGRONAV_LOOP_BODY void Run(float* x, int64_t n) {...} };
//   RoutedLoop<Clamp>(route)(x, n);
//
// The body is always inlined, so that each route's build compiles it with
// that route's instructions.
#pragma once

#include "nn/kernel_route.hpp"

#define AGRONAV_LOOP_BODY inline __attribute__((always_inline))

namespace agronav::nn {
namespace routed_loop_detail {

#if AGRONAV_X86_KERNELS
template <class Loop, class... Args>
__attribute__((target("avx512f,avx512bw,avx512vl,avx2,fma"))) void Avx512(Args... args) {
  Loop::Run(args...);
}
template <class Loop, class... Args>
__attribute__((target("avx2,fma"))) void Avx2(Args... args) {
  Loop::Run(args...);
}
#endif

template <class Loop, class... Args>
void Portable(Args... args) {
  Loop::Run(args...);
}

template <class Loop, class... Args>
auto Pick(KernelRoute route, void (*)(Args...)) -> void (*)(Args...) {
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) return &Avx512<Loop, Args...>;
  if (route == KernelRoute::kAvx2) return &Avx2<Loop, Args...>;
#endif
  (void)route;
  return &Portable<Loop, Args...>;
}

}  // namespace routed_loop_detail

// The build of Loop::Run (one function, not overloaded) for `route`.
template <class Loop>
auto RoutedLoop(KernelRoute route) {
  return routed_loop_detail::Pick<Loop>(route, &Loop::Run);
}

}  // namespace agronav::nn

// Internal: eight floats as one value of GCC's vector extension, for the
// plain loops (the portable and AVX2 routes, and aarch64): one AVX2
// register, two of SSE or NEON. Sums kept in such a value stay in registers
// across a loop where GCC 12 keeps an array of sums in memory, and its
// element-wise arithmetic is what the target has, with no intrinsics.
#pragma once

#include <cstring>

#include "nn/routed_loop.hpp"

// Always inlined, these functions never pass a vector by the ABI that GCC
// warns of (-Wpsabi) for the builds without AVX: silenced here for their
// definitions; GCC repeats the note at the end of a file that uses them, so
// that file silences it too.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace agronav::nn {

using FloatLanes = float __attribute__((vector_size(32)));
inline constexpr int kFloatLanes = 8;

AGRONAV_LOOP_BODY FloatLanes LoadLanes(const float* p) {
  FloatLanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
AGRONAV_LOOP_BODY void StoreLanes(float* p, FloatLanes v) { std::memcpy(p, &v, sizeof v); }
AGRONAV_LOOP_BODY FloatLanes MaxLanes(FloatLanes v, float s) { return v > s ? v : s - FloatLanes{}; }

}  // namespace agronav::nn

#pragma GCC diagnostic pop

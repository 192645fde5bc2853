// Internal: libtorch's bilinear resize along one axis (align_corners =
// false), as source indices and weights, for the loops that resize without a
// resized copy of the map (add_resized.hpp, argmax_of_resized.hpp).
#pragma once

#include <cstdint>
#include <vector>

namespace agronav::nn {

// Output index o reads (1 - w_hi) * in[lo] + w_hi * in[hi]: the pixel centre
// mapped back, clamped at 0, and its next neighbour unless at the border.
struct BilinearTap {
  int64_t lo, hi;
  float w_hi;
};

// One tap per output index, for `in` source samples resized to `out`.
std::vector<BilinearTap> BilinearTaps(int64_t in, int64_t out);

}  // namespace agronav::nn

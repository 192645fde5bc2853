#include "nn/kernels/bilinear_taps.hpp"

#include <algorithm>

namespace agronav::nn {

std::vector<BilinearTap> BilinearTaps(int64_t in, int64_t out) {
  std::vector<BilinearTap> taps(out);
  // In float32, as libtorch computes them (area_pixel_compute_source_index).
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  for (int64_t o = 0; o < out; ++o) {
    const float source = std::max(scale * (static_cast<float>(o) + 0.5f) - 0.5f, 0.0f);
    const int64_t lo = static_cast<int64_t>(source);
    taps[o] = {lo, lo + (lo < in - 1 ? 1 : 0), source - static_cast<float>(lo)};
  }
  return taps;
}

}  // namespace agronav::nn

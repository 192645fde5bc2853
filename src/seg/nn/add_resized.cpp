#include "add_resized.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <vector>

#include "bfloat16_bits.hpp"
#include "bilinear_taps.hpp"
#include "layers.hpp"

namespace agronav::nn {
namespace {

inline float Load(const float* p) { return *p; }
inline float Load(const std::uint16_t* p) { return BFloat16ToFloat(*p); }
inline void Store(float* p, float v) { *p = v; }
inline void Store(std::uint16_t* p, float v) { *p = FloatToBFloat16(v); }

// One output pixel's channels: out = max(out + the four source pixels,
// weighted as libtorch weights them, floor); floor 0 is a ReLU, -inf none.
template <class T>
inline void AddBlend(T* out, const T* a, const T* b, const T* c, const T* d, float wy, float wx, float floor,
                     int64_t channels) {
  const float wy0 = 1.0f - wy, wx0 = 1.0f - wx;
  for (int64_t k = 0; k < channels; ++k) {
    const float v = wy0 * (wx0 * Load(a + k) + wx * Load(b + k)) + wy * (wx0 * Load(c + k) + wx * Load(d + k));
    Store(out + k, std::max(Load(out + k) + v, floor));
  }
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void AddBlendFloat(
    float* out, const float* a, const float* b, const float* c, const float* d, float wy, float wx, float floor,
    int64_t channels) {
  AddBlend(out, a, b, c, d, wy, wx, floor, channels);
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void AddBlendBFloat16(
    std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c, const std::uint16_t* d,
    float wy, float wx, float floor, int64_t channels) {
  AddBlend(out, a, b, c, d, wy, wx, floor, channels);
}

template <class T, class Blend>
void AddResized(T* y, const T* coarse, int64_t n, int64_t channels, int64_t height, int64_t width, int64_t coarse_height,
                int64_t coarse_width, float floor, Blend blend) {
  const std::vector<BilinearTap> rows = BilinearTaps(coarse_height, height), cols = BilinearTaps(coarse_width, width);
  at::parallel_for(0, n * height, 1, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const int64_t image = row / height;
      const BilinearTap& r = rows[row % height];
      const T* top = coarse + (image * coarse_height + r.lo) * coarse_width * channels;
      const T* bottom = coarse + (image * coarse_height + r.hi) * coarse_width * channels;
      T* out = y + row * width * channels;
      for (int64_t x = 0; x < width; ++x) {
        const BilinearTap& c = cols[x];
        blend(out + x * channels, top + c.lo * channels, top + c.hi * channels, bottom + c.lo * channels,
              bottom + c.hi * channels, r.w_hi, c.w_hi, floor, channels);
      }
    }
  });
}

}  // namespace

torch::Tensor& AddResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse, Activation act) {
  RECORD_FUNCTION("agronav::AddResizedInPlace", std::vector<c10::IValue>({y, coarse}));
  const auto cl = at::MemoryFormat::ChannelsLast;
  assert(y.dim() == 4 && coarse.dim() == 4 && y.size(0) == coarse.size(0) && y.size(1) == coarse.size(1));
  assert(y.scalar_type() == coarse.scalar_type());
  if (!y.is_contiguous(cl) || (y.scalar_type() != torch::kFloat && y.scalar_type() != torch::kBFloat16)) {
    y = Activate(y.add_(Resize(coarse, {y.size(2), y.size(3)})), act);
    return y;
  }
  const bool relu = act == Activation::kReLU;
  const float floor = relu ? 0.0f : -std::numeric_limits<float>::infinity();
  const torch::Tensor source = coarse.contiguous(cl);
  const int64_t n = y.size(0), c = y.size(1);
  if (y.scalar_type() == torch::kFloat) {
    AddResized(y.data_ptr<float>(), source.data_ptr<float>(), n, c, y.size(2), y.size(3), source.size(2),
               source.size(3), floor, AddBlendFloat);
  } else {
    AddResized(reinterpret_cast<std::uint16_t*>(y.data_ptr<at::BFloat16>()),
               reinterpret_cast<const std::uint16_t*>(source.data_ptr<at::BFloat16>()), n, c, y.size(2), y.size(3),
               source.size(2), source.size(3), floor, AddBlendBFloat16);
  }
  if (!relu) y = Activate(y, act);
  return y;
}

}  // namespace agronav::nn

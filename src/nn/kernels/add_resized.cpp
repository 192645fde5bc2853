#include "nn/kernels/add_resized.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/bilinear_taps.hpp"
#include "nn/kernels/x86/add_resized_avx512.hpp"
#include "nn/layers.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

inline void Store(float* p, float v) { *p = v; }
inline void Store(std::uint16_t* p, float v) { *p = FloatToBFloat16(v); }

// How the resized value v goes into the map's value y: max(y + v, floor)
// (floor 0 is a ReLU, -inf none), or y * v.
enum class Combine { kAdd, kMultiply };

template <Combine kCombine>
inline float Combined(float y, float v, float floor) {
  return kCombine == Combine::kAdd ? std::max(y + v, floor) : y * v;
}

// One output pixel's channels: out combined with the four source pixels,
// weighted as libtorch weights them. The portable and AVX2 routes (the
// AVX-512 one: x86/add_resized_avx512.cpp).
template <Combine kCombine, class T>
struct BlendLoop {
  static AGRONAV_LOOP_BODY void Run(T* out, const T* a, const T* b, const T* c, const T* d, float wy, float wx,
                                    float floor, int64_t channels) {
    const float wy0 = 1.0f - wy, wx0 = 1.0f - wx;
    for (int64_t k = 0; k < channels; ++k) {
      const float v =
          wy0 * (wx0 * AsFloat(a[k]) + wx * AsFloat(b[k])) + wy * (wx0 * AsFloat(c[k]) + wx * AsFloat(d[k]));
      Store(out + k, Combined<kCombine>(AsFloat(out[k]), v, floor));
    }
  }
};

// The blend of one pixel's channels on `route`.
template <Combine kCombine, class T>
auto BlendFor(KernelRoute route) {
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) {
    using Blend = decltype(&BlendLoop<kCombine, T>::Run);
    return kCombine == Combine::kAdd ? static_cast<Blend>(avx512::BlendAdded) : static_cast<Blend>(avx512::BlendMultiplied);
  }
#endif
  return RoutedLoop<BlendLoop<kCombine, T>>(route);
}

// Every pixel of y combined by `blend` with its four source pixels of coarse.
template <class T, class Blend>
void BlendRowsResized(T* y, const T* coarse, int64_t n, int64_t channels, int64_t height, int64_t width,
                      int64_t coarse_height, int64_t coarse_width, float floor, Blend blend) {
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

// y combined in place with coarse resized to its size, in one pass where
// both are channels-last maps of one type, float32 or bfloat16; returns
// false (y untouched) where not.
template <Combine kCombine>
bool CombineResized(torch::Tensor& y, const torch::Tensor& coarse, float floor, KernelRoute route) {
  const auto cl = at::MemoryFormat::ChannelsLast;
  assert(y.dim() == 4 && coarse.dim() == 4 && y.size(0) == coarse.size(0) && y.size(1) == coarse.size(1));
  assert(y.scalar_type() == coarse.scalar_type());
  if (!y.is_contiguous(cl) || (y.scalar_type() != torch::kFloat && y.scalar_type() != torch::kBFloat16)) return false;
  const torch::Tensor source = coarse.contiguous(cl);
  const int64_t n = y.size(0), c = y.size(1);
  if (y.scalar_type() == torch::kFloat) {
    BlendRowsResized(y.data_ptr<float>(), source.data_ptr<float>(), n, c, y.size(2), y.size(3), source.size(2),
                     source.size(3), floor, BlendFor<kCombine, float>(route));
  } else {
    const auto blend = BlendFor<kCombine, std::uint16_t>(route);
    BlendRowsResized(reinterpret_cast<std::uint16_t*>(y.data_ptr<at::BFloat16>()),
                     reinterpret_cast<const std::uint16_t*>(source.data_ptr<at::BFloat16>()), n, c, y.size(2),
                     y.size(3), source.size(2), source.size(3), floor, blend);
  }
  return true;
}

}  // namespace

torch::Tensor& AddResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse, Activation act, KernelRoute route) {
  RECORD_FUNCTION("agronav::AddResizedInPlace", std::vector<c10::IValue>({y, coarse}));
  const bool relu = act == Activation::kReLU;
  const float floor = relu ? 0.0f : -std::numeric_limits<float>::infinity();
  if (!CombineResized<Combine::kAdd>(y, coarse, floor, route)) {
    y = Activate(y.add_(Resize(coarse, {y.size(2), y.size(3)})), act);
    return y;
  }
  if (!relu) y = Activate(y, act);
  return y;
}

torch::Tensor& MultiplyResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse, KernelRoute route) {
  RECORD_FUNCTION("agronav::MultiplyResizedInPlace", std::vector<c10::IValue>({y, coarse}));
  if (!CombineResized<Combine::kMultiply>(y, coarse, 0.0f, route)) y.mul_(Resize(coarse, {y.size(2), y.size(3)}));
  return y;
}

}  // namespace agronav::nn

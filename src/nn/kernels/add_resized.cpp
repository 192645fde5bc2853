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
#include "nn/kernels/x86/avx512_lanes.hpp"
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
// weighted as libtorch weights them. The portable and AVX2 routes.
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

#if AGRONAV_X86_KERNELS
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp

// The same with AVX-512, on 16 float32 lanes: the blend of the four source
// vectors combined with `out`.
template <Combine kCombine>
AGRONAV_AVX512 inline __m512 Blended(__m512 out, __m512 a, __m512 b, __m512 c, __m512 d, __m512 wy, __m512 wx,
                                     __m512 lowest) {
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 wy0 = _mm512_sub_ps(one, wy), wx0 = _mm512_sub_ps(one, wx);
  const __m512 top = _mm512_add_ps(_mm512_mul_ps(wx0, a), _mm512_mul_ps(wx, b));
  const __m512 bottom = _mm512_add_ps(_mm512_mul_ps(wx0, c), _mm512_mul_ps(wx, d));
  const __m512 v = _mm512_add_ps(_mm512_mul_ps(wy0, top), _mm512_mul_ps(wy, bottom));
  if constexpr (kCombine == Combine::kMultiply) return _mm512_mul_ps(out, v);
  // max(lowest, sum) keeps a NaN sum, as std::max(sum, floor) does.
  return _mm512_max_ps(lowest, _mm512_add_ps(out, v));
}

template <Combine kCombine>
AGRONAV_AVX512 void BlendAvx512(float* out, const float* a, const float* b, const float* c, const float* d, float wy,
                                float wx, float floor, int64_t channels) {
  const __m512 vy = _mm512_set1_ps(wy), vx = _mm512_set1_ps(wx), lowest = _mm512_set1_ps(floor);
  for (int64_t k = 0; k < channels; k += 16) {
    const __mmask16 m = FirstLanes(channels - k);
    const __m512 v = Blended<kCombine>(Load16(out + k, m), Load16(a + k, m), Load16(b + k, m), Load16(c + k, m),
                                       Load16(d + k, m), vy, vx, lowest);
    Store16(out + k, m, v);
  }
}

// bfloat16: 32 channels a load, as two float32 vectors without shuffles: a
// bfloat16 is the top half of a float32, so the odd channels are the 32-bit
// lanes with their low half cleared, the even ones the lanes shifted up.
// (GCC's vectorization of the portable loop, a widening per 16 values, ran
// at half the float32 speed though it moves half the bytes.)
AGRONAV_AVX512 inline __m512 OddChannels(__m512i x) {
  return _mm512_castsi512_ps(_mm512_and_si512(x, _mm512_set1_epi32(static_cast<int>(0xFFFF0000u))));
}
AGRONAV_AVX512 inline __m512 EvenChannels(__m512i x) { return _mm512_castsi512_ps(_mm512_slli_epi32(x, 16)); }

template <Combine kCombine>
AGRONAV_AVX512 void BlendAvx512(std::uint16_t* out, const std::uint16_t* a, const std::uint16_t* b,
                                const std::uint16_t* c, const std::uint16_t* d, float wy, float wx, float floor,
                                int64_t channels) {
  const __m512 vy = _mm512_set1_ps(wy), vx = _mm512_set1_ps(wx), lowest = _mm512_set1_ps(floor);
  for (int64_t k = 0; k < channels; k += 32) {
    const __mmask32 m = FirstLanes32(channels - k);
    const __m512i o = _mm512_maskz_loadu_epi16(m, out + k), pa = _mm512_maskz_loadu_epi16(m, a + k);
    const __m512i pb = _mm512_maskz_loadu_epi16(m, b + k), pc = _mm512_maskz_loadu_epi16(m, c + k);
    const __m512i pd = _mm512_maskz_loadu_epi16(m, d + k);
    const __m512i odd = RoundedToBFloat16High(Blended<kCombine>(OddChannels(o), OddChannels(pa), OddChannels(pb),
                                                                OddChannels(pc), OddChannels(pd), vy, vx, lowest));
    const __m512i even = RoundedToBFloat16High(Blended<kCombine>(EvenChannels(o), EvenChannels(pa), EvenChannels(pb),
                                                                 EvenChannels(pc), EvenChannels(pd), vy, vx, lowest));
    const __m512i high = _mm512_set1_epi32(static_cast<int>(0xFFFF0000u));
    _mm512_mask_storeu_epi16(out + k, m, _mm512_or_si512(_mm512_and_si512(odd, high), _mm512_srli_epi32(even, 16)));
  }
}

#pragma GCC diagnostic pop
#endif  // AGRONAV_X86_KERNELS

// The blend of one pixel's channels on `route`.
template <Combine kCombine, class T>
auto BlendFor(KernelRoute route) {
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) return static_cast<decltype(&BlendLoop<kCombine, T>::Run)>(BlendAvx512<kCombine>);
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

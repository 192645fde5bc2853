#include "nn/kernels/channel_mean.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <cstdint>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/avx512_lanes.hpp"

namespace agronav::nn {
namespace {

// sum[c] += pixels [0, count) of x, channel c; the portable loop.
template <class T>
void AddPixels(const T* x, int64_t count, int64_t channels, float* sum) {
  for (int64_t p = 0; p < count; ++p)
    for (int64_t c = 0; c < channels; ++c) sum[c] += AsFloat(x[p * channels + c]);
}

#if AGRONAV_X86_KERNELS
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside its intrinsics, see avx512_lanes.hpp
// The same, 128 channels at a time (eight vectors of sums in registers):
// each pixel's channels are read front to back, as they lie in memory.
template <class T>
AGRONAV_AVX512 void AddPixelsAvx512(const T* x, int64_t count, int64_t channels, float* sum) {
  constexpr int kVectors = 8;
  for (int64_t c0 = 0; c0 < channels; c0 += 16 * kVectors) {
    __m512 acc[kVectors];
    __mmask16 m[kVectors];
    for (int v = 0; v < kVectors; ++v) {
      const int64_t c = c0 + 16 * v;
      m[v] = c < channels ? FirstLanes(channels - c) : 0;
      acc[v] = _mm512_maskz_loadu_ps(m[v], sum + c);
    }
    for (int64_t p = 0; p < count; ++p) {
      const T* pixel = x + p * channels + c0;
      for (int v = 0; v < kVectors; ++v) acc[v] = _mm512_add_ps(acc[v], Load16(pixel + 16 * v, m[v]));
    }
    for (int v = 0; v < kVectors; ++v) _mm512_mask_storeu_ps(sum + c0 + 16 * v, m[v], acc[v]);
  }
}
#pragma GCC diagnostic pop
#endif  // AGRONAV_X86_KERNELS

// The mean of each channel, times `scale` (an int8 map's), as `type`.
template <class T>
torch::Tensor Mean(const torch::Tensor& x, const T* data, bool avx512, float scale, torch::ScalarType type) {
  const int64_t n = x.size(0), c = x.size(1), pixels = x.size(2) * x.size(3);
  // Fixed chunks of pixels, each summed on its own and added in order.
  constexpr int64_t kChunk = 256;
  const int64_t chunks = (pixels + kChunk - 1) / kChunk;
  std::vector<float> partial(n * chunks * c, 0.0f);
  at::parallel_for(0, n * chunks, 1, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const int64_t item = i / chunks, first = (i % chunks) * kChunk;
      const int64_t count = std::min(kChunk, pixels - first);
      const T* from = data + (item * pixels + first) * c;
      float* sum = partial.data() + i * c;
#if AGRONAV_X86_KERNELS
      if (avx512) {
        AddPixelsAvx512(from, count, c, sum);
        continue;
      }
#endif
      AddPixels(from, count, c, sum);
    }
  });
  // The chunks' sums added in order and scaled, written as `type` here: two
  // libtorch operations fewer per block (a frame has 8-9 blocks).
  const float factor = scale / static_cast<float>(pixels);
  torch::Tensor mean = torch::empty({n, c, 1, 1}, torch::dtype(type));
  auto* out_float = type == torch::kFloat ? mean.data_ptr<float>() : nullptr;
  auto* out_bfloat16 = type == torch::kBFloat16 ? reinterpret_cast<std::uint16_t*>(mean.data_ptr<at::BFloat16>()) : nullptr;
  for (int64_t item = 0; item < n; ++item)
    for (int64_t ch = 0; ch < c; ++ch) {
      float total = 0.0f;
      for (int64_t k = 0; k < chunks; ++k) total += partial[(item * chunks + k) * c + ch];
      const float value = total * factor;
      if (out_float) out_float[item * c + ch] = value;
      else out_bfloat16[item * c + ch] = FloatToBFloat16(value);
    }
  return mean;
}

}  // namespace

torch::Tensor ChannelMean(const torch::Tensor& x, KernelRoute route) {
  RECORD_FUNCTION("agronav::ChannelMean", std::vector<c10::IValue>({x}));
  TORCH_CHECK(x.dim() == 4, "ChannelMean: [N, C, H, W]");
  const auto type = x.scalar_type();
  const bool fast = x.is_contiguous(at::MemoryFormat::ChannelsLast) &&
                    (type == torch::kFloat || type == torch::kBFloat16 || type == torch::kQInt8 || type == torch::kQUInt8);
  if (!fast) return torch::adaptive_avg_pool2d(x, {1, 1});
  const bool avx512 = UsesAvx512(route);
  if (type == torch::kFloat) return Mean(x, x.data_ptr<float>(), avx512, 1.0f, type);
  if (type == torch::kBFloat16)
    return Mean(x, reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>()), avx512, 1.0f, type);
  TORCH_CHECK(x.q_zero_point() == 0, "ChannelMean: int8 maps have zero point 0");
  const float scale = static_cast<float>(x.q_scale());
  if (type == torch::kQInt8)
    return Mean(x, reinterpret_cast<const std::int8_t*>(x.data_ptr<c10::qint8>()), avx512, scale, torch::kFloat);
  return Mean(x, reinterpret_cast<const std::uint8_t*>(x.data_ptr<c10::quint8>()), avx512, scale, torch::kFloat);
}

}  // namespace agronav::nn

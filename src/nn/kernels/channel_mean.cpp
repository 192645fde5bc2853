#include "nn/kernels/channel_mean.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <cstdint>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/channel_mean_avx512.hpp"

namespace agronav::nn {
namespace {

// sum[c] += pixels [0, count) of x, channel c; the portable loop (the
// AVX-512 one: x86/channel_mean_avx512.cpp).
template <class T>
void AddPixels(const T* x, int64_t count, int64_t channels, float* sum) {
  for (int64_t p = 0; p < count; ++p)
    for (int64_t c = 0; c < channels; ++c) sum[c] += AsFloat(x[p * channels + c]);
}

// The mean of each channel, times `scale` (an int8 map's), as `type`.
template <class T>
torch::Tensor Mean(const torch::Tensor& x, const T* data, bool on_avx512, float scale, torch::ScalarType type) {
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
      if (on_avx512) {
        avx512::AddPixels(from, count, c, sum);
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
  const bool on_avx512 = UsesAvx512(route);
  if (type == torch::kFloat) return Mean(x, x.data_ptr<float>(), on_avx512, 1.0f, type);
  if (type == torch::kBFloat16)
    return Mean(x, reinterpret_cast<const std::uint16_t*>(x.data_ptr<at::BFloat16>()), on_avx512, 1.0f, type);
  TORCH_CHECK(x.q_zero_point() == 0, "ChannelMean: int8 maps have zero point 0");
  const float scale = static_cast<float>(x.q_scale());
  if (type == torch::kQInt8)
    return Mean(x, reinterpret_cast<const std::int8_t*>(x.data_ptr<c10::qint8>()), on_avx512, scale, torch::kFloat);
  return Mean(x, reinterpret_cast<const std::uint8_t*>(x.data_ptr<c10::quint8>()), on_avx512, scale, torch::kFloat);
}

}  // namespace agronav::nn

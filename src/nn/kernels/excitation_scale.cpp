#include "nn/kernels/excitation_scale.hpp"

#include <ATen/record_function.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/x86/excitation_scale_avx512.hpp"

namespace agronav::nn {
namespace {

// The portable loop: 16 partial sums, so that a compiler may vectorize it
// without reassociating (the AVX-512 one: x86/excitation_scale_avx512.cpp).
template <class A, class B>
inline float Dot(const A* a, const B* b, int64_t n) {
  float lanes[16] = {};
  int64_t i = 0;
  for (; i + 16 <= n; i += 16)
    for (int j = 0; j < 16; ++j) lanes[j] += AsFloat(a[i + j]) * AsFloat(b[i + j]);
  float sum = 0;
  for (; i < n; ++i) sum += AsFloat(a[i]) * AsFloat(b[i]);
  for (const float lane : lanes) sum += lane;
  return sum;
}

inline float Stored(float v, float) { return v; }
inline std::uint16_t Stored(float v, std::uint16_t) { return FloatToBFloat16(v); }

inline float HardSigmoid(float v) { return std::clamp(v + 3.0f, 0.0f, 6.0f) / 6.0f; }  // libtorch's

// The dot products of each route.
struct PortableDot {
  template <class A, class B>
  float operator()(const A* a, const B* b, int64_t n) const { return Dot(a, b, n); }
};
#if AGRONAV_X86_KERNELS
struct Avx512Dot {
  template <class A, class B>
  float operator()(const A* a, const B* b, int64_t n) const { return avx512::Dot(a, b, n); }
};
#endif

// One image: `hidden` holds the S reduced values.
template <class Dots, class M, class W>
void Excite(const M* means, const W* reduce_weight, const W* reduce_bias, const W* expand_weight, const W* expand_bias,
            int64_t channels, int64_t squeezed, float* hidden, W* out) {
  const Dots dot;
  for (int64_t s = 0; s < squeezed; ++s)
    hidden[s] = std::max(0.0f, AsFloat(reduce_bias[s]) + dot(reduce_weight + s * channels, means, channels));
  for (int64_t c = 0; c < channels; ++c)
    out[c] = Stored(HardSigmoid(AsFloat(expand_bias[c]) + dot(expand_weight + c * squeezed, hidden, squeezed)), W{});
}

// [O, I, 1, 1] weights laid out as [O][I].
bool RowsOfInputs(const torch::Tensor& w) {
  return w.dim() == 4 && w.size(2) == 1 && w.size(3) == 1 && w.stride(0) == w.size(1) && w.stride(1) == 1;
}

template <class W>
W* Data(const torch::Tensor& t) {
  if constexpr (std::is_same_v<W, float>)
    return t.data_ptr<float>();
  else
    return reinterpret_cast<std::uint16_t*>(t.data_ptr<at::BFloat16>());
}

template <class M, class W>
void ExciteAll(const torch::Tensor& means, const torch::Tensor& w1, const torch::Tensor& b1, const torch::Tensor& w2,
               const torch::Tensor& b2, torch::Tensor& out, bool on_avx512) {
  const int64_t n = means.size(0), channels = w1.size(1), squeezed = w1.size(0);
  std::vector<float> hidden(squeezed);
  const M* m = Data<M>(means);
  W* o = Data<W>(out);
  auto excite = Excite<PortableDot, M, W>;
#if AGRONAV_X86_KERNELS
  if (on_avx512) excite = Excite<Avx512Dot, M, W>;
#endif
  for (int64_t i = 0; i < n; ++i)
    excite(m + i * channels, Data<W>(w1), Data<W>(b1), Data<W>(w2), Data<W>(b2), channels, squeezed, hidden.data(),
           o + i * channels);
}

}  // namespace

torch::Tensor ExcitationScale(const torch::Tensor& means_in, const torch::Tensor& reduce_weight,
                              const torch::Tensor& reduce_bias, const torch::Tensor& expand_weight,
                              const torch::Tensor& expand_bias, KernelRoute route) {
  RECORD_FUNCTION("agronav::ExcitationScale", std::vector<c10::IValue>({means_in}));
  const auto type = reduce_weight.scalar_type();
  TORCH_CHECK(type == torch::kFloat || type == torch::kBFloat16, "ExcitationScale: float32 or bfloat16 weights");
  TORCH_CHECK(expand_weight.scalar_type() == type && reduce_bias.scalar_type() == type &&
                  expand_bias.scalar_type() == type,
              "ExcitationScale: the weights and biases are of one type");
  const int64_t channels = reduce_weight.size(1), squeezed = reduce_weight.size(0);
  TORCH_CHECK(means_in.dim() == 4 && means_in.size(1) == channels && means_in.size(2) == 1 && means_in.size(3) == 1,
              "ExcitationScale: means [N, C, 1, 1] for the weights' C");
  TORCH_CHECK(expand_weight.size(0) == channels && expand_weight.size(1) == squeezed && reduce_bias.numel() == squeezed &&
                  expand_bias.numel() == channels,
              "ExcitationScale: the two layers do not match");
  const auto rows = [](const torch::Tensor& w) { return RowsOfInputs(w) ? w : w.contiguous(); };
  const torch::Tensor w1 = rows(reduce_weight), w2 = rows(expand_weight);
  const torch::Tensor b1 = reduce_bias.contiguous(), b2 = expand_bias.contiguous();
  const torch::Tensor means =
      means_in.scalar_type() == torch::kBFloat16 ? means_in.contiguous() : means_in.to(torch::kFloat).contiguous();
  torch::Tensor out = torch::empty({means.size(0), channels, 1, 1}, torch::dtype(type));
  const bool bfloat16_means = means.scalar_type() == torch::kBFloat16;
  const bool on_avx512 = UsesAvx512(route);
  if (type == torch::kFloat) {
    if (bfloat16_means)
      ExciteAll<std::uint16_t, float>(means, w1, b1, w2, b2, out, on_avx512);
    else
      ExciteAll<float, float>(means, w1, b1, w2, b2, out, on_avx512);
  } else {
    if (bfloat16_means)
      ExciteAll<std::uint16_t, std::uint16_t>(means, w1, b1, w2, b2, out, on_avx512);
    else
      ExciteAll<float, std::uint16_t>(means, w1, b1, w2, b2, out, on_avx512);
  }
  return out;
}

}  // namespace agronav::nn

#include "nn/kernels/classified_up_step.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>
#include <vector>

#include "nn/bfloat16_bits.hpp"
#include "nn/kernels/bilinear_taps.hpp"
#include "nn/kernels/float_lanes.hpp"
#include "nn/kernels/quantized_map.hpp"
#include "nn/kernels/classified_up_step_rows.hpp"
#include "nn/kernels/x86/classified_up_step_avx512.hpp"
#include "nn/routed_loop.hpp"

// RowPlain's vectors (float_lanes.hpp) never cross a call: GCC's ABI note
// for the builds without AVX, given at the end of the file, does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace agronav::nn {
namespace {

StepWeights WeightsOf(const torch::Tensor& skip_weight, const torch::Tensor& classifier_weight,
                      const torch::Tensor& classifier_bias, float skip_scale, bool bfloat16) {
  StepWeights w;
  w.channels = skip_weight.size(0);
  w.inputs = skip_weight.size(1);
  w.classes = classifier_weight.defined() ? classifier_weight.size(0) : 0;  // 0: no classifier (RefinedUpStep)
  const int64_t padded = w.classes <= 8 ? 8 : (w.classes + 15) / 16 * 16;
  const torch::Tensor skip = (skip_weight.to(torch::kFloat).reshape({w.channels, w.inputs}) * skip_scale).t().contiguous();
  w.skip.assign(skip.data_ptr<float>(), skip.data_ptr<float>() + skip.numel());
  if (w.classes > 0) {
    const torch::Tensor classifier = classifier_weight.to(torch::kFloat).reshape({w.classes, w.channels}).contiguous();
    w.classifier.assign(padded * w.channels, 0.0f);
    std::copy_n(classifier.data_ptr<float>(), classifier.numel(), w.classifier.begin());
    const torch::Tensor bias = classifier_bias.to(torch::kFloat).contiguous();
    w.bias.assign(padded, 0.0f);
    std::copy_n(bias.data_ptr<float>(), w.classes, w.bias.begin());
    w.classifier_by_channel.resize(w.classifier.size());
    for (int64_t k = 0; k < padded; ++k)
      for (int64_t c = 0; c < w.channels; ++c) w.classifier_by_channel[c * padded + k] = w.classifier[k * w.channels + c];
  }
  if (!bfloat16) return w;
  w.paired_inputs = (w.inputs + 1) / 2 * 2;
  w.skip_pairs.assign(w.paired_inputs * w.channels, 0);
  for (int64_t k = 0; k < w.inputs; ++k)
    for (int64_t c = 0; c < w.channels; ++c)
      w.skip_pairs[(k / 2 * w.channels + c) * 2 + k % 2] = FloatToBFloat16(w.skip[k * w.channels + c]);
  w.classifier_bfloat16.resize(w.classifier.size());
  std::transform(w.classifier.begin(), w.classifier.end(), w.classifier_bfloat16.begin(), FloatToBFloat16);
  return w;
}

// The plain loop (the portable and AVX2 routes), also for shapes the
// AVX-512 one does not take, in GCC's vectors (float_lanes.hpp): pixels in
// blocks of kPlainPixels, 16 channels at a time, so that each weight load
// serves the block's pixels and the block's 12 sums stay in registers (one
// pixel at a time the loop waited on its loads: 14.5 ms for the head's last
// step at 640x360 on an AVX2 EPYC, slower than the steps one by one in
// oneDNN); the ReLU's outputs go through a small buffer into the
// classifier, eight classes of kPlainPixels pixels at a time. In eight
// scalar locals GCC 12 did not vectorise it. Each sum keeps its order: a
// channel's blend, then its skip inputs in order; a class's channels in
// order (the same values whatever the block).
constexpr int kPlainPixels = 6;

struct RowPlain {
  // hidden[p][c] = relu(blend + skip conv) of pixel p for the channels
  // [c_begin, c_end), kVectors vectors of channels at a time (c_end -
  // c_begin a multiple of them).
  template <int kPixels, int kVectors>
  static AGRONAV_LOOP_BODY void Hidden(const float* skip, const float* blended, const BilinearTap* taps,
                                       const StepWeights& w, int64_t c_begin, int64_t c_end, float* hidden) {
    const int64_t s_count = w.inputs, c_count = w.channels;
    for (int64_t c = c_begin; c + kVectors * kFloatLanes <= c_end; c += kVectors * kFloatLanes) {
      FloatLanes h[kPixels][kVectors];
#pragma GCC unroll 6
      for (int p = 0; p < kPixels; ++p) {
        const float* a = blended + taps[p].lo * c_count + c;
        const float* b = blended + taps[p].hi * c_count + c;
        const float hi = taps[p].w_hi, lo = 1.0f - hi;
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j)
          h[p][j] = lo * LoadLanes(a + j * kFloatLanes) + hi * LoadLanes(b + j * kFloatLanes);
      }
      const float* wk = w.skip.data() + c;
      for (int64_t k = 0; k < s_count; ++k, wk += c_count) {
        FloatLanes weight[kVectors];
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j) weight[j] = LoadLanes(wk + j * kFloatLanes);
#pragma GCC unroll 6
        for (int p = 0; p < kPixels; ++p) {
          const float v = skip[p * s_count + k];
#pragma GCC unroll 2
          for (int j = 0; j < kVectors; ++j) h[p][j] += weight[j] * v;
        }
      }
#pragma GCC unroll 6
      for (int p = 0; p < kPixels; ++p)
#pragma GCC unroll 2
        for (int j = 0; j < kVectors; ++j)
          StoreLanes(hidden + p * c_count + c + j * kFloatLanes, MaxLanes(h[p][j], 0.0f));
    }
  }

  // The channels past the last multiple of 8, one at a time.
  template <int kPixels>
  static AGRONAV_LOOP_BODY void HiddenTail(const float* skip, const float* blended, const BilinearTap* taps,
                                           const StepWeights& w, int64_t c_begin, float* hidden) {
    const int64_t s_count = w.inputs, c_count = w.channels;
    for (int p = 0; p < kPixels; ++p) {
      const float* a = blended + taps[p].lo * c_count;
      const float* b = blended + taps[p].hi * c_count;
      const float hi = taps[p].w_hi, lo = 1.0f - hi;
      for (int64_t c = c_begin; c < c_count; ++c) {
        float v = lo * a[c] + hi * b[c];
        for (int64_t k = 0; k < s_count; ++k) v += w.skip[k * c_count + c] * skip[p * s_count + k];
        hidden[p * c_count + c] = std::max(v, 0.0f);
      }
    }
  }

  template <int kPixels>
  static AGRONAV_LOOP_BODY void Classes(const float* hidden, const StepWeights& w, float* out) {
    const int64_t c_count = w.channels;
    const int64_t k_padded = static_cast<int64_t>(w.bias.size());  // a multiple of kFloatLanes
    for (int64_t k0 = 0; k0 < k_padded; k0 += kFloatLanes) {
      FloatLanes sums[kPixels] = {};
      const float* wc = w.classifier_by_channel.data() + k0;
      for (int64_t ch = 0; ch < c_count; ++ch, wc += k_padded) {
        const FloatLanes weight = LoadLanes(wc);
#pragma GCC unroll 6
        for (int p = 0; p < kPixels; ++p) sums[p] += weight * hidden[p * c_count + ch];
      }
      for (int p = 0; p < kPixels; ++p)
        for (int64_t j = 0; j < kFloatLanes && k0 + j < w.classes; ++j)
          out[p * w.classes + k0 + j] = w.bias[k0 + j] + sums[p][j];
    }
  }

  template <int kPixels>
  static AGRONAV_LOOP_BODY void Pixels(const float* skip, const float* blended, const BilinearTap* taps,
                                       const StepWeights& w, float* hidden, float* out) {
    const int64_t c_count = w.channels;
    const int64_t c16 = c_count / (2 * kFloatLanes) * (2 * kFloatLanes), c8 = c_count / kFloatLanes * kFloatLanes;
    Hidden<kPixels, 2>(skip, blended, taps, w, 0, c16, hidden);
    Hidden<kPixels, 1>(skip, blended, taps, w, c16, c8, hidden);
    HiddenTail<kPixels>(skip, blended, taps, w, c8, hidden);
    Classes<kPixels>(hidden, w, out);
  }

  static AGRONAV_LOOP_BODY void Run(const float* skip, const float* blended, const BilinearTap* taps, int64_t width,
                                    const StepWeights& w, float* out) {
    std::vector<float> hidden(kPlainPixels * w.channels);
    int64_t x = 0;
    for (; x + kPlainPixels <= width; x += kPlainPixels)
      Pixels<kPlainPixels>(skip + x * w.inputs, blended, taps + x, w, hidden.data(), out + x * w.classes);
    for (; x < width; ++x) Pixels<1>(skip + x * w.inputs, blended, taps + x, w, hidden.data(), out + x * w.classes);
  }
};

bool AVX512Takes(int64_t channels, int64_t classes) { return channels % 16 == 0 && channels <= 128 && classes <= 16; }

bool TakesBFloat16(bool no_float32_map, int64_t channels, int64_t classes, KernelRoute route) {
  return no_float32_map && route == KernelRoute::kAvx512BFloat16 && AVX512Takes(channels, classes) &&
         channels % 32 == 0;
}

RowLoop ChooseLoop(int64_t channels, int64_t classes, KernelRoute route, bool bfloat16) {
#if AGRONAV_X86_KERNELS
  if (bfloat16 || (UsesAvx512(route) && AVX512Takes(channels, classes)))
    return avx512::UpStepRowLoop(channels, classes, bfloat16);
#endif
  assert(!bfloat16);
  return {RoutedLoop<RowPlain>(route), nullptr};
}

template <class T>
void BlendRows(const T* top, const T* bottom, float wy, int64_t count, float* out, bool on_avx512) {
#if AGRONAV_X86_KERNELS
  if (on_avx512) return avx512::BlendRows(top, bottom, wy, count, out);
#endif
  for (int64_t i = 0; i < count; ++i) out[i] = (1.0f - wy) * AsFloat(top[i]) + wy * AsFloat(bottom[i]);
}

// A row of skip values as float32 (for float32 products): float32 maps as
// they are, others converted into `buffer`.
template <class S>
const float* Float32Row(const S* in, int64_t count, std::vector<float>& buffer, bool on_avx512) {
  if constexpr (std::is_same_v<S, float>) {
    return in;
  } else {
    buffer.resize(count);
#if AGRONAV_X86_KERNELS
    if (on_avx512) {
      avx512::ToFloat(in, count, buffer.data());
      return buffer.data();
    }
#endif
    for (int64_t i = 0; i < count; ++i) buffer[i] = AsFloat(in[i]);
    return buffer.data();
  }
}

// The same as bfloat16, each pixel's values padded to an even count (exact
// for int8 maps and bfloat16 ones).
template <class S>
const std::uint16_t* BFloat16Row(const S* in, int64_t width, const StepWeights& w, std::vector<std::uint16_t>& buffer) {
  if constexpr (std::is_same_v<S, std::uint16_t>) {
    if (w.paired_inputs == w.inputs) return in;
  }
  buffer.resize(width * w.paired_inputs);
  if (w.paired_inputs == w.inputs) {
#if AGRONAV_X86_KERNELS
    avx512::ToBFloat16(in, width * w.inputs, buffer.data());
#else
    for (int64_t i = 0; i < width * w.inputs; ++i) buffer[i] = FloatToBFloat16(AsFloat(in[i]));
#endif
  } else {
    for (int64_t x = 0; x < width; ++x) {
      for (int64_t k = 0; k < w.inputs; ++k)
        buffer[x * w.paired_inputs + k] = FloatToBFloat16(AsFloat(in[x * w.inputs + k]));
      buffer[x * w.paired_inputs + w.inputs] = 0;  // the pad of the last pair
    }
  }
  return buffer.data();
}

struct Geometry {
  int64_t n, height, width, coarse_height, coarse_width;
};

// RowLoop's refine for an output of type O (bfloat16 bits or int8 integers).
template <class O>
RowFunction<std::uint16_t, O> RefineFor(const RowLoop& loop) {
  if constexpr (std::is_same_v<O, std::uint16_t>)
    return loop.refine;
  else
    return loop.refine_int8;
}

template <class S, class T, class O>
void Rows(const S* skip, const T* coarse, const Geometry& g, const StepWeights& w, const RowLoop& loop, O* out,
          bool on_avx512) {
  const std::vector<BilinearTap> rows = BilinearTaps(g.coarse_height, g.height);
  const std::vector<BilinearTap> cols = BilinearTaps(g.coarse_width, g.width);
  const int64_t coarse_row = g.coarse_width * w.channels, skip_row = g.width * w.inputs;
  at::parallel_for(0, g.n * g.height, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> blended(coarse_row), float32_row;
    std::vector<std::uint16_t> bfloat16_row;
    for (int64_t row = begin; row < end; ++row) {
      const BilinearTap& r = rows[row % g.height];
      const T* image = coarse + row / g.height * g.coarse_height * coarse_row;
      BlendRows(image + r.lo * coarse_row, image + r.hi * coarse_row, r.w_hi, coarse_row, blended.data(), on_avx512);
      const S* in = skip + row * skip_row;
      if constexpr (!std::is_same_v<O, float>) {
        RefineFor<O>(loop)(BFloat16Row(in, g.width, w, bfloat16_row), blended.data(), cols.data(), g.width, w,
                           out + row * g.width * w.channels);
      } else {
        float* logits = out + row * g.width * w.classes;
        if (loop.bfloat16)
          loop.bfloat16(BFloat16Row(in, g.width, w, bfloat16_row), blended.data(), cols.data(), g.width, w, logits);
        else
          loop.float32(Float32Row(in, skip_row, float32_row, on_avx512), blended.data(), cols.data(), g.width, w,
                       logits);
      }
    }
  });
}

template <class S, class O>
void RowsOf(const S* skip, const torch::Tensor& coarse, const Geometry& g, const StepWeights& w, const RowLoop& loop,
            O* out, bool on_avx512) {
  if (coarse.scalar_type() == torch::kBFloat16)
    Rows(skip, reinterpret_cast<const std::uint16_t*>(coarse.data_ptr<at::BFloat16>()), g, w, loop, out, on_avx512);
  else
    Rows(skip, coarse.data_ptr<float>(), g, w, loop, out, on_avx512);
}

}  // namespace

bool ClassifiedUpStepTakesBFloat16(const torch::Tensor& skip, const torch::Tensor& coarse, int64_t classes,
                                   KernelRoute route) {
  const bool no_float32_map = (skip.is_quantized() || skip.scalar_type() == torch::kBFloat16) &&
                              coarse.scalar_type() == torch::kBFloat16;
  return TakesBFloat16(no_float32_map, coarse.size(1), classes, route);
}

namespace {

// The maps as the loops take them: channels-last; skip float32, bfloat16 or
// int8, coarse float32 or bfloat16 (other types converted to float32).
// `caller` names the function in the messages.
std::pair<torch::Tensor, torch::Tensor> LoopMaps(const torch::Tensor& skip_in, const torch::Tensor& coarse_in,
                                                 const torch::Tensor& skip_weight, const char* caller) {
  TORCH_CHECK(skip_in.dim() == 4 && coarse_in.dim() == 4 && skip_in.size(0) == coarse_in.size(0), caller,
              ": skip and coarse are [N, *, H, W] maps of one batch");
  TORCH_CHECK(skip_weight.size(1) == skip_in.size(1) && skip_weight.size(0) == coarse_in.size(1), caller,
              ": the skip weights do not match the maps' channels");
  const auto cl = at::MemoryFormat::ChannelsLast;
  torch::Tensor skip = skip_in.contiguous(cl);
  assert(!skip.is_quantized() || skip.q_zero_point() == 0);
  if (!skip.is_quantized() && skip.scalar_type() != torch::kFloat && skip.scalar_type() != torch::kBFloat16)
    skip = skip.to(torch::kFloat).contiguous(cl);
  torch::Tensor coarse = coarse_in.contiguous(cl);
  if (coarse.scalar_type() != torch::kFloat && coarse.scalar_type() != torch::kBFloat16)
    coarse = coarse.to(torch::kFloat).contiguous(cl);
  return {skip, coarse};
}

// The rows of the step into `out` (logits, or RefinedUpStep's map), for
// skip's type.
template <class O>
void RunRows(const torch::Tensor& skip, const torch::Tensor& coarse, const StepWeights& w, const RowLoop& loop, O* out,
             bool on_avx512) {
  const Geometry g{skip.size(0), skip.size(2), skip.size(3), coarse.size(2), coarse.size(3)};
  switch (skip.scalar_type()) {
    case torch::kQInt8:
      RowsOf(reinterpret_cast<const std::int8_t*>(skip.data_ptr<c10::qint8>()), coarse, g, w, loop, out, on_avx512);
      break;
    case torch::kQUInt8:
      RowsOf(reinterpret_cast<const std::uint8_t*>(skip.data_ptr<c10::quint8>()), coarse, g, w, loop, out,
             on_avx512);
      break;
    case torch::kBFloat16:
      RowsOf(reinterpret_cast<const std::uint16_t*>(skip.data_ptr<at::BFloat16>()), coarse, g, w, loop, out,
             on_avx512);
      break;
    default:
      RowsOf(skip.data_ptr<float>(), coarse, g, w, loop, out, on_avx512);
  }
}

float SkipScale(const torch::Tensor& skip) { return skip.is_quantized() ? static_cast<float>(skip.q_scale()) : 1.0f; }

}  // namespace

torch::Tensor ClassifiedUpStep(const torch::Tensor& skip_in, const torch::Tensor& skip_weight,
                               const torch::Tensor& coarse_in, const torch::Tensor& classifier_weight,
                               const torch::Tensor& classifier_bias, KernelRoute route) {
  RECORD_FUNCTION("agronav::ClassifiedUpStep", std::vector<c10::IValue>({skip_in, coarse_in}));
  TORCH_CHECK(classifier_weight.size(1) == coarse_in.size(1) && classifier_bias.numel() == classifier_weight.size(0),
              "ClassifiedUpStep: the classifier does not match the maps' channels");
  const auto [skip, coarse] = LoopMaps(skip_in, coarse_in, skip_weight, "ClassifiedUpStep");
  const int64_t channels = coarse.size(1), classes = classifier_weight.size(0);
  const bool bfloat16 = ClassifiedUpStepTakesBFloat16(skip, coarse, classes, route);
  const StepWeights w = WeightsOf(skip_weight, classifier_weight, classifier_bias, SkipScale(skip), bfloat16);
  torch::Tensor logits = torch::empty({skip.size(0), classes, skip.size(2), skip.size(3)},
                                      torch::dtype(torch::kFloat).memory_format(at::MemoryFormat::ChannelsLast));
  RunRows(skip, coarse, w, ChooseLoop(channels, classes, route, bfloat16), logits.data_ptr<float>(),
          UsesAvx512(route));
  return logits;
}

bool RefinedUpStepTakes(const torch::Tensor& skip, const torch::Tensor& coarse) {
  return ClassifiedUpStepTakesBFloat16(skip, coarse, 0, FastestRoute());
}

torch::Tensor RefinedUpStep(const torch::Tensor& skip_in, const torch::Tensor& skip_weight,
                            const torch::Tensor& coarse_in, float output_scale) {
  RECORD_FUNCTION("agronav::RefinedUpStep", std::vector<c10::IValue>({skip_in, coarse_in}));
  const auto [skip, coarse] = LoopMaps(skip_in, coarse_in, skip_weight, "RefinedUpStep");
  TORCH_CHECK(RefinedUpStepTakes(skip, coarse), "RefinedUpStep: maps or CPU it does not take (see RefinedUpStepTakes)");
  const int64_t channels = coarse.size(1);
  StepWeights w = WeightsOf(skip_weight, {}, {}, SkipScale(skip), true);
  const RowLoop loop = ChooseLoop(channels, 0, KernelRoute::kAvx512BFloat16, true);
  const std::vector<int64_t> sizes{skip.size(0), channels, skip.size(2), skip.size(3)};
  if (output_scale > 0) {
    w.output_inverse_scale = 1.0f / output_scale;
    torch::Tensor q = EmptyInt8(sizes, output_scale, true);
    RunRows(skip, coarse, w, loop, reinterpret_cast<std::uint8_t*>(q.data_ptr<c10::quint8>()), true);
    return q;
  }
  torch::Tensor x = torch::empty(sizes, torch::dtype(torch::kBFloat16).memory_format(at::MemoryFormat::ChannelsLast));
  RunRows(skip, coarse, w, loop, reinterpret_cast<std::uint16_t*>(x.data_ptr<at::BFloat16>()), true);
  return x;
}

}  // namespace agronav::nn

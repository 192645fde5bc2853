#include "nn/kernels/argmax_of_resized.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>

#include "nn/kernels/bilinear_taps.hpp"
#include "nn/kernels/padded_taps.hpp"
#include "nn/kernels/x86/argmax_of_resized_avx512.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

// One axis: for each output index, the source indices and their weights,
// the resizes of the chain composed (in double; weights of 0 dropped).
struct AxisTaps {
  std::vector<int64_t> begin;  // output o's taps are [begin[o], begin[o + 1])
  std::vector<int64_t> source;
  std::vector<float> weight;
  int64_t size() const { return static_cast<int64_t>(begin.size()) - 1; }
  int64_t count(int64_t o) const { return begin[o + 1] - begin[o]; }
};

AxisTaps ComposedTaps(int64_t in, const std::vector<int64_t>& chain) {
  std::vector<std::map<int64_t, double>> current(in);
  for (int64_t i = 0; i < in; ++i) current[i][i] = 1.0;
  for (const int64_t out : chain) {
    if (out == static_cast<int64_t>(current.size())) continue;  // a resize to the same size is the identity
    const std::vector<BilinearTap> taps = BilinearTaps(static_cast<int64_t>(current.size()), out);
    std::vector<std::map<int64_t, double>> next(out);
    for (int64_t o = 0; o < out; ++o) {
      // libtorch weighs the low neighbour with 1 - w_hi, rounded to float32.
      const double w_lo = 1.0f - taps[o].w_hi, w_hi = taps[o].w_hi;
      for (const auto& [s, w] : current[taps[o].lo]) next[o][s] += w_lo * w;
      for (const auto& [s, w] : current[taps[o].hi]) next[o][s] += w_hi * w;
    }
    current = std::move(next);
  }
  AxisTaps axis;
  axis.begin.push_back(0);
  for (const auto& sources : current) {
    for (const auto& [s, w] : sources)
      if (w != 0.0) {
        axis.source.push_back(s);
        axis.weight.push_back(static_cast<float>(w));
      }
    axis.begin.push_back(static_cast<int64_t>(axis.source.size()));
  }
  return axis;
}

// The padded form of the taps (padded_taps.hpp) and its windows.
void FindWindows(PaddedTaps& p) {
  p.local.assign(p.source.size(), 0);
  for (int64_t begin = 0; begin < p.size; begin += 16) {
    const int64_t end = std::min(p.size, begin + 16);
    int32_t lo = std::numeric_limits<int32_t>::max(), hi = -1;
    for (int64_t t = 0; t < p.taps; ++t)
      for (int64_t o = begin; o < end; ++o)
        if (p.weight[t * p.size + o] != 0.0f) {
          lo = std::min(lo, p.source[t * p.size + o]);
          hi = std::max(hi, p.source[t * p.size + o]);
        }
    const bool fits = hi < 0 || hi - lo < 16;
    p.window.push_back(fits ? std::max(lo, 0) : -1);
    if (!fits) continue;
    for (int64_t t = 0; t < p.taps; ++t)
      for (int64_t o = begin; o < end; ++o)
        if (p.weight[t * p.size + o] != 0.0f) p.local[t * p.size + o] = p.source[t * p.size + o] - p.window.back();
  }
}

PaddedTaps Padded(const AxisTaps& axis) {
  PaddedTaps p;
  p.size = axis.size();
  for (int64_t o = 0; o < p.size; ++o) p.taps = std::max(p.taps, axis.count(o));
  p.source.assign(p.taps * p.size, 0);
  p.weight.assign(p.taps * p.size, 0.0f);
  for (int64_t o = 0; o < p.size; ++o)
    for (int64_t t = 0; t < axis.count(o); ++t) {
      p.source[t * p.size + o] = static_cast<int32_t>(axis.source[axis.begin[o] + t]);
      p.weight[t * p.size + o] = axis.weight[axis.begin[o] + t];
    }
  FindWindows(p);
  return p;
}

// A source row resized along the width, planar: out[k * width + x]. The row
// is made planar first (`plane`, K x w), so that every class is one loop
// over x with the taps as gathers; taps beyond an output's own are weight 0.
// (The AVX-512 loop: x86/argmax_of_resized_avx512.cpp.)
struct ResizeRow {
  static AGRONAV_LOOP_BODY void Run(const float* __restrict row, int64_t classes, int64_t source_width,
                                    const PaddedTaps& cols, float* __restrict plane, float* __restrict out) {
    for (int64_t i = 0; i < source_width; ++i)
      for (int64_t k = 0; k < classes; ++k) plane[k * source_width + i] = row[i * classes + k];
    const int64_t width = cols.size;
    for (int64_t k = 0; k < classes; ++k) {
      const float* __restrict p = plane + k * source_width;
      float* __restrict o = out + k * width;
      for (int64_t x = 0; x < width; ++x) o[x] = cols.weight[x] * p[cols.source[x]];
      for (int64_t t = 1; t < cols.taps; ++t) {
        const int32_t* __restrict s = cols.source.data() + t * width;
        const float* __restrict w = cols.weight.data() + t * width;
        for (int64_t x = 0; x < width; ++x) o[x] += w[x] * p[s[x]];
      }
    }
  }
};

// sum = sum of weight[i] * rows[i]: n floats.
AGRONAV_LOOP_BODY void BlendRows(const float* const* rows, const float* weight, int64_t n_rows, int64_t n,
                                 float* __restrict sum) {
  {
    const float* __restrict r = rows[0];
    for (int64_t j = 0; j < n; ++j) sum[j] = weight[0] * r[j];
  }
  for (int64_t i = 1; i < n_rows; ++i) {
    const float* __restrict r = rows[i];
    const float w = weight[i];
    for (int64_t j = 0; j < n; ++j) sum[j] += w * r[j];
  }
}

// Where values[x] > best[x]: best[x] = values[x], index[x] = class_index. The
// index is kept as a float, as wide as the values, so that both selects
// vectorize (a uint8 one beside float compares does not).
AGRONAV_LOOP_BODY void KeepLarger(const float* __restrict values, float class_index, int64_t width,
                                  float* __restrict best, float* __restrict index) {
  for (int64_t x = 0; x < width; ++x) {
    const bool larger = values[x] > best[x];
    best[x] = larger ? values[x] : best[x];
    index[x] = larger ? class_index : index[x];
  }
}

// The blended row, then each pixel's first largest class.
struct BlendAndArgmax {
  static AGRONAV_LOOP_BODY void Run(const float* const* rows, const float* weight, int64_t n_rows, int64_t classes,
                                    int64_t width, float* __restrict sum, float* __restrict best,
                                    float* __restrict index, std::uint8_t* __restrict label) {
    BlendRows(rows, weight, n_rows, classes * width, sum);
    for (int64_t x = 0; x < width; ++x) best[x] = sum[x];
    for (int64_t x = 0; x < width; ++x) index[x] = 0.0f;
    for (int64_t k = 1; k < classes; ++k) KeepLarger(sum + k * width, static_cast<float>(k), width, best, index);
    for (int64_t x = 0; x < width; ++x) label[x] = static_cast<std::uint8_t>(index[x]);
  }
};

// The blended row as linear colour models of 4 planes each (a for the
// colour's 3 channels, then b), each evaluated with the row's colours
// (`colour`: 3 planes of `width`, in [0, 1]) into its first plane; then 0
// where no model is above 0, else 1 + the first largest.
struct BlendAndArgmaxOfLinearModels {
  static AGRONAV_LOOP_BODY void Run(const float* const* rows, const float* weight, int64_t n_rows, int64_t planes,
                                    int64_t width, const float* __restrict colour, float* __restrict sum,
                                    float* __restrict best, float* __restrict index, std::uint8_t* __restrict label) {
    BlendRows(rows, weight, n_rows, planes * width, sum);
    const float* __restrict c0 = colour;
    const float* __restrict c1 = colour + width;
    const float* __restrict c2 = colour + 2 * width;
    for (int64_t x = 0; x < width; ++x) best[x] = 0.0f;
    for (int64_t x = 0; x < width; ++x) index[x] = 0.0f;
    for (int64_t m = 0; m < planes / 4; ++m) {
      float* __restrict value = sum + 4 * m * width;
      const float* __restrict a1 = value + width;
      const float* __restrict a2 = value + 2 * width;
      const float* __restrict b = value + 3 * width;
      for (int64_t x = 0; x < width; ++x) value[x] = value[x] * c0[x] + a1[x] * c1[x] + a2[x] * c2[x] + b[x];
      KeepLarger(value, static_cast<float>(m + 1), width, best, index);
    }
    for (int64_t x = 0; x < width; ++x) label[x] = static_cast<std::uint8_t>(index[x]);
  }
};

// The width-resized source rows one thread has made, by row index: output
// rows in order need the same few source rows in turn.
class RowCache {
 public:
  RowCache(size_t slots, int64_t floats) : keys_(slots, -1), rows_(slots, std::vector<float>(floats)) {}
  // The row `key`, made by `make(float*)` unless cached; the rows in `keep`
  // (the current output row's other sources) are not evicted.
  template <class Make>
  const float* Get(int64_t key, const std::vector<int64_t>& keep, const Make& make) {
    for (size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] == key) return rows_[i].data();
    size_t victim = 0;
    while (std::find(keep.begin(), keep.end(), keys_[victim]) != keep.end()) ++victim;
    assert(victim < keys_.size());
    keys_[victim] = key;
    make(rows_[victim].data());
    return rows_[victim].data();
  }

 private:
  std::vector<int64_t> keys_;
  std::vector<std::vector<float>> rows_;
};

// Both axes' taps for a source size and a chain of sizes. Video frames ask
// for the same ones every frame; composing them (maps of taps per output)
// took about 15% of the pass at 640x360, on one thread while the other waited.
struct ChainTaps {
  AxisTaps rows;
  PaddedTaps cols;
};

const ChainTaps& TapsFor(int64_t h, int64_t w, const std::vector<int64_t>& heights, const std::vector<int64_t>& widths) {
  // The last chain this thread asked for.
  thread_local std::vector<int64_t> key;
  thread_local ChainTaps taps;
  std::vector<int64_t> wanted{h, w};
  wanted.insert(wanted.end(), heights.begin(), heights.end());
  wanted.insert(wanted.end(), widths.begin(), widths.end());
  if (wanted != key) {
    taps = {ComposedTaps(h, heights), Padded(ComposedTaps(w, widths))};
    key = std::move(wanted);
  }
  return taps;
}

// Resizes the planes [N, P, h, w] along `sizes` one output row at a time and
// hands each output row to `decide(sources, weights, count, image, y, width,
// label row)`, where the sources are the row's width-resized source rows (P
// planes of the output width each) and the weights their rows' taps.
// Returns uint8 [N, H, W].
template <class Decide>
torch::Tensor LabelResizedRows(const char* name, const torch::Tensor& planes,
                               const std::vector<std::array<int64_t, 2>>& sizes, KernelRoute route,
                               const Decide& decide) {
  TORCH_CHECK(planes.dim() == 4 && planes.size(1) >= 1, name, ": planes [N, P, h, w] with P >= 1");
  const int64_t n = planes.size(0), count = planes.size(1), h = planes.size(2), w = planes.size(3);
  std::vector<int64_t> heights, widths;
  for (const auto& [height, width] : sizes) {
    TORCH_CHECK(height > 0 && width > 0, name, ": sizes must be positive");
    heights.push_back(height);
    widths.push_back(width);
  }
  const ChainTaps& taps = TapsFor(h, w, heights, widths);
  const AxisTaps& rows = taps.rows;
  const PaddedTaps& cols = taps.cols;
  const int64_t height = rows.size(), width = cols.size;
  // [N, h, w, P] float32: each source pixel's planes side by side.
  const torch::Tensor source = planes.to(torch::kFloat).permute({0, 2, 3, 1}).contiguous();
  const float* src = source.data_ptr<float>();
  torch::Tensor labels = torch::empty({n, height, width}, torch::kUInt8);
  std::uint8_t* dst = labels.data_ptr<std::uint8_t>();
  auto resize_row = RoutedLoop<ResizeRow>(route);
#if AGRONAV_X86_KERNELS
  if (UsesAvx512(route)) resize_row = avx512::ResizeRow;
#endif
  int64_t most_taps = 1;
  for (int64_t y = 0; y < height; ++y) most_taps = std::max(most_taps, rows.count(y));

  at::parallel_for(0, n * height, 16, [&](int64_t begin, int64_t end) {
    RowCache cache(static_cast<size_t>(most_taps) + 1, count * width);
    std::vector<float> plane(count * w);
    std::vector<const float*> inputs;
    std::vector<int64_t> keys;
    for (int64_t row = begin; row < end; ++row) {
      const int64_t image = row / height, y = row % height;
      keys.clear();
      for (int64_t t = rows.begin[y]; t < rows.begin[y + 1]; ++t) keys.push_back(image * h + rows.source[t]);
      inputs.clear();
      for (const int64_t key : keys)
        inputs.push_back(cache.Get(key, keys, [&](float* out) {
          resize_row(src + key * w * count, count, w, cols, plane.data(), out);
        }));
      decide(inputs.data(), rows.weight.data() + rows.begin[y], static_cast<int64_t>(inputs.size()), image, y, width,
             dst + row * width);
    }
  });
  return labels;
}

}  // namespace

torch::Tensor ArgmaxOfResized(const torch::Tensor& logits, const std::vector<std::array<int64_t, 2>>& sizes,
                              KernelRoute route) {
  RECORD_FUNCTION("agronav::ArgmaxOfResized", std::vector<c10::IValue>({logits}));
  TORCH_CHECK(logits.dim() == 4 && logits.size(1) <= 255, "ArgmaxOfResized: logits [N, K, h, w] with 1 <= K <= 255");
  const int64_t classes = logits.size(1);
  const auto blend_and_argmax = RoutedLoop<BlendAndArgmax>(route);
  // Per thread, kept between rows and frames: the blended row, the running best.
  return LabelResizedRows(
      "ArgmaxOfResized", logits, sizes, route,
      [&](const float* const* rows, const float* weight, int64_t n_rows, int64_t, int64_t, int64_t width,
          std::uint8_t* label) {
        thread_local std::vector<float> sum, best, index;
        sum.resize(classes * width), best.resize(width), index.resize(width);
        blend_and_argmax(rows, weight, n_rows, classes, width, sum.data(), best.data(), index.data(), label);
      });
}

torch::Tensor ArgmaxOfResizedLinearModels(const torch::Tensor& models, const torch::Tensor& colour,
                                          const std::vector<std::array<int64_t, 2>>& sizes, KernelRoute route) {
  RECORD_FUNCTION("agronav::ArgmaxOfResizedLinearModels", std::vector<c10::IValue>({models, colour}));
  TORCH_CHECK(models.dim() == 4 && models.size(1) % 4 == 0 && models.size(1) / 4 <= 254,
              "ArgmaxOfResizedLinearModels: models [N, 4 M, h, w] with 1 <= M <= 254");
  TORCH_CHECK(!sizes.empty(), "ArgmaxOfResizedLinearModels: at least one size");
  const int64_t height = sizes.back()[0], width = sizes.back()[1];
  TORCH_CHECK(colour.dim() == 4 && colour.scalar_type() == torch::kUInt8 && colour.size(0) == models.size(0) &&
                  colour.size(1) == height && colour.size(2) == width && colour.size(3) == 3,
              "ArgmaxOfResizedLinearModels: colour uint8 [N, H, W, 3] at the last size");
  const torch::Tensor pixels = colour.contiguous();
  const std::uint8_t* colours = pixels.data_ptr<std::uint8_t>();
  const int64_t planes = models.size(1);
  const auto blend_and_argmax = RoutedLoop<BlendAndArgmaxOfLinearModels>(route);
  return LabelResizedRows(
      "ArgmaxOfResizedLinearModels", models, sizes, route,
      [&](const float* const* rows, const float* weight, int64_t n_rows, int64_t image, int64_t y, int64_t,
          std::uint8_t* label) {
        thread_local std::vector<float> sum, best, index, channels;
        sum.resize(planes * width), best.resize(width), index.resize(width), channels.resize(3 * width);
        const std::uint8_t* p = colours + (image * height + y) * width * 3;
        for (int64_t x = 0; x < width; ++x)
          for (int64_t c = 0; c < 3; ++c) channels[c * width + x] = p[3 * x + c] * (1.0f / 255);
        blend_and_argmax(rows, weight, n_rows, planes, width, channels.data(), sum.data(), best.data(), index.data(),
                         label);
      });
}

}  // namespace agronav::nn

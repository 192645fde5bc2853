#include "nn/kernels/guided_filter.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <ATen/Parallel.h>

#include "agronav/error.hpp"
#include "nn/routed_loop.hpp"

namespace agronav::nn {
namespace {

// Planes of h x w floats, one after another, in the thread's buffer for
// their use, kept for the next frame (megabytes, which would otherwise be
// mapped and faulted in again every time); not zeroed (each plane is written
// before it is read). One Planes of a use at a time on a thread.
enum class Use { kColour, kMean, kInverseCovariance, kProducts, kCorrelation, kJoint, kModel, kCount };

class Planes {
 public:
  Planes(Use use, int count, int height, int width) : h(height), w(width), use_(use) {
    if (InUse(use)) throw std::logic_error("guided filter: two filters at once on one thread share its buffers");
    InUse(use) = true;
    std::vector<float>& buffer = Buffer(use);
    const size_t size = static_cast<size_t>(count) * height * width;
    if (buffer.size() < size) buffer.resize(size);
    data_ = buffer.data();
  }
  ~Planes() { InUse(use_) = false; }
  Planes(const Planes&) = delete;
  Planes& operator=(const Planes&) = delete;

  float* operator[](int k) { return data_ + static_cast<size_t>(k) * h * w; }
  const float* operator[](int k) const { return data_ + static_cast<size_t>(k) * h * w; }

  const int h, w;

 private:
  static std::vector<float>& Buffer(Use use) {
    thread_local std::vector<float> buffers[static_cast<int>(Use::kCount)];
    return buffers[static_cast<int>(use)];
  }
  static bool& InUse(Use use) {
    thread_local bool in_use[static_cast<int>(Use::kCount)] = {};
    return in_use[static_cast<int>(use)];
  }
  Use use_;
  float* data_ = nullptr;
};

// Window means of a plane, border pixels repeated: running sums down the
// columns, then the sums along each row by doubling (sums of 1, 2, 4, ...
// neighbours, of which the window's length takes its binary digits: 4
// passes for 9 taps). Every loop runs over contiguous floats (vectorised,
// built per route). padded, doubled: w + 2 r floats; total: w.
struct WindowMeanLoop {
  static AGRONAV_LOOP_BODY void Run(const float* in, float* out, int h, int w, int r, float* padded, float* doubled,
                                    float* total) {
    const int length = 2 * r + 1, padded_size = w + 2 * r;
    auto row = [&](int y) { return in + static_cast<size_t>(std::clamp(y, 0, h - 1)) * w; };
    float* column_sum = padded + r;
    std::fill(column_sum, column_sum + w, 0.0f);
    for (int d = -r; d <= r; ++d) {
      const float* source = row(d);
      for (int x = 0; x < w; ++x) column_sum[x] += source[x];
    }
    const float scale = 1.0f / static_cast<float>(length * length);
    for (int y = 0; y < h; ++y) {
      std::fill(padded, padded + r, column_sum[0]);
      std::fill(padded + r + w, padded + padded_size, column_sum[w - 1]);
      // out[x] = scale * (padded[x] + ... + padded[x + length - 1]).
      std::fill(total, total + w, 0.0f);
      std::copy(padded, padded + padded_size, doubled);  // sums of 1
      int offset = 0;
      for (int span = 1; span <= length; span *= 2) {
        if (length & span) {  // this digit: the next `span` taps
          const float* d = doubled + offset;
          for (int x = 0; x < w; ++x) total[x] += d[x];
          offset += span;
        }
        if (span * 2 > length) break;
        const int n = padded_size - 2 * span + 1;  // sums of 2 span that stay inside
        for (int x = 0; x < n; ++x) doubled[x] += doubled[x + span];
      }
      float* o = out + static_cast<size_t>(y) * w;
      for (int x = 0; x < w; ++x) o[x] = total[x] * scale;
      const float* enter = row(y + r + 1);
      const float* leave = row(y - r);
      for (int x = 0; x < w; ++x) column_sum[x] += enter[x] - leave[x];
    }
  }
};

class WindowMean {
 public:
  WindowMean(int h, int w, int radius, KernelRoute route)
      : h_(h), w_(w), r_(radius), padded_(w + 2 * radius), doubled_(padded_.size()), total_(w),
        loop_(RoutedLoop<WindowMeanLoop>(route)) {}

  void operator()(const float* in, float* out) {
    loop_(in, out, h_, w_, r_, padded_.data(), doubled_.data(), total_.data());
  }

 private:
  int h_, w_, r_;
  std::vector<float> padded_, doubled_, total_;
  decltype(RoutedLoop<WindowMeanLoop>(KernelRoute::kPortable)) loop_;
};

// The inverse of each window's regularised colour covariance, from the
// window means of the colour (m) and of its products (r): the adjugate over
// the determinant (positive definite: eps > 0). Plain arrays, so that the
// loop vectorises.
struct InvertCovariances {
  static AGRONAV_LOOP_BODY void Run(const float* __restrict m0, const float* __restrict m1,
                                    const float* __restrict m2, const float* __restrict r00,
                                    const float* __restrict r01, const float* __restrict r02,
                                    const float* __restrict r11, const float* __restrict r12,
                                    const float* __restrict r22, float e, int n, float* __restrict i00,
                                    float* __restrict i01, float* __restrict i02, float* __restrict i11,
                                    float* __restrict i12, float* __restrict i22) {
    for (int i = 0; i < n; ++i) {
      const float s00 = r00[i] - m0[i] * m0[i] + e, s01 = r01[i] - m0[i] * m1[i], s02 = r02[i] - m0[i] * m2[i];
      const float s11 = r11[i] - m1[i] * m1[i] + e, s12 = r12[i] - m1[i] * m2[i], s22 = r22[i] - m2[i] * m2[i] + e;
      const float c00 = s11 * s22 - s12 * s12, c01 = s02 * s12 - s01 * s22, c02 = s01 * s12 - s02 * s11;
      const float c11 = s00 * s22 - s02 * s02, c12 = s01 * s02 - s00 * s12, c22 = s00 * s11 - s01 * s01;
      const float scale = 1.0f / (s00 * c00 + s01 * c01 + s02 * c02);
      i00[i] = c00 * scale, i01[i] = c01 * scale, i02[i] = c02 * scale;
      i11[i] = c11 * scale, i12[i] = c12 * scale, i22[i] = c22 * scale;
    }
  }
};

// Each window's least-squares fit of the map on the colour: a = inverse
// covariance x (mean(colour x map) - mean(colour) mean(map)), b = mean(map) -
// a . mean(colour).
struct FitWindows {
  static AGRONAV_LOOP_BODY void Run(const float* __restrict m0, const float* __restrict m1,
                                    const float* __restrict m2, const float* __restrict i00,
                                    const float* __restrict i01, const float* __restrict i02,
                                    const float* __restrict i11, const float* __restrict i12,
                                    const float* __restrict i22, const float* __restrict mean_cp0,
                                    const float* __restrict mean_cp1, const float* __restrict mean_cp2,
                                    const float* __restrict mean_p, int n, float* __restrict a0,
                                    float* __restrict a1, float* __restrict a2, float* __restrict b) {
    for (int i = 0; i < n; ++i) {
      const float v0 = mean_cp0[i] - m0[i] * mean_p[i], v1 = mean_cp1[i] - m1[i] * mean_p[i];
      const float v2 = mean_cp2[i] - m2[i] * mean_p[i];
      const float x0 = i00[i] * v0 + i01[i] * v1 + i02[i] * v2;
      const float x1 = i01[i] * v0 + i11[i] * v1 + i12[i] * v2;
      const float x2 = i02[i] * v0 + i12[i] * v1 + i22[i] * v2;
      a0[i] = x0, a1[i] = x1, a2[i] = x2;
      b[i] = mean_p[i] - (x0 * m0[i] + x1 * m1[i] + x2 * m2[i]);
    }
  }
};

}  // namespace

// The guide's colour (3 planes, in [0, 1]), its window means (3) and the
// inverse of its regularised window covariance (6: the symmetric 3x3's upper
// triangle, row by row).
struct GuidedFilter::Guide {
  int radius;
  KernelRoute route;
  Planes colour, mean, inverse_covariance;
  Guide(const cv::Mat& bgr, int radius, double eps, KernelRoute route);
};

GuidedFilter::Guide::Guide(const cv::Mat& bgr, int window_radius, double eps, KernelRoute kernel_route)
    : radius(window_radius),
      route(kernel_route),
      colour(Use::kColour, 3, bgr.rows, bgr.cols),
      mean(Use::kMean, 3, bgr.rows, bgr.cols),
      inverse_covariance(Use::kInverseCovariance, 6, bgr.rows, bgr.cols) {
  const int h = bgr.rows, w = bgr.cols;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    float *c0 = colour[0] + y * w, *c1 = colour[1] + y * w, *c2 = colour[2] + y * w;
    for (int x = 0; x < w; ++x)
      c0[x] = p[3 * x] * (1.0f / 255), c1[x] = p[3 * x + 1] * (1.0f / 255), c2[x] = p[3 * x + 2] * (1.0f / 255);
  }
  Planes products(Use::kProducts, 6, h, w), correlation(Use::kCorrelation, 6, h, w);
  // The window means of the 3 colours and their 6 products, a plane a task.
  at::parallel_for(0, 9, 1, [&](int64_t begin, int64_t end) {
    static const int pairs[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    WindowMean window(h, w, radius, route);
    for (int64_t task = begin; task < end; ++task) {
      if (task < 3) {
        window(colour[static_cast<int>(task)], mean[static_cast<int>(task)]);
        continue;
      }
      const int k = static_cast<int>(task) - 3;
      const float *a = colour[pairs[k][0]], *b = colour[pairs[k][1]];
      float* o = products[k];
      for (int i = 0; i < h * w; ++i) o[i] = a[i] * b[i];
      window(products[k], correlation[k]);
    }
  });
  at::parallel_for(0, h, 16, [&](int64_t begin, int64_t end) {
    const size_t i = static_cast<size_t>(begin) * w;
    RoutedLoop<InvertCovariances>(route)(mean[0] + i, mean[1] + i, mean[2] + i, correlation[0] + i,
                                         correlation[1] + i, correlation[2] + i, correlation[3] + i,
                                         correlation[4] + i, correlation[5] + i,
                                         static_cast<float>(eps), static_cast<int>((end - begin) * w),
                                         inverse_covariance[0] + i, inverse_covariance[1] + i,
                                         inverse_covariance[2] + i, inverse_covariance[3] + i,
                                         inverse_covariance[4] + i, inverse_covariance[5] + i);
  });
}

GuidedFilter::GuidedFilter(const cv::Mat& guide, int radius, double eps, KernelRoute route) {
  if (guide.type() != CV_8UC3 || guide.empty())
    throw InputError("guided filter: the guide must be a non-empty 8-bit 3-channel image");
  if (radius < 1 || !(eps > 0))
    throw ConfigError("guided filter: radius must be >= 1 and eps > 0 (radius " + std::to_string(radius) + ", eps " +
                      std::to_string(eps) + ")");
  guide_ = std::make_unique<Guide>(guide, radius, eps, route);
}

GuidedFilter::~GuidedFilter() = default;

void GuidedFilter::FitMeans(const cv::Mat& map, float* means) const {
  const Guide& g = *guide_;
  const int h = g.colour.h, w = g.colour.w, n = h * w;
  if (map.type() != CV_32FC1 || map.rows != h || map.cols != w)
    throw InputError("guided filter: the map must be CV_32FC1 of the guide's size");
  WindowMean window(h, w, g.radius, g.route);
  Planes joint(Use::kJoint, 4, h, w), model(Use::kModel, 4, h, w);
  // The window means of colour x map and of the map, then each window's fit.
  for (int y = 0; y < h; ++y) std::copy_n(map.ptr<float>(y), w, joint[3] + y * w);
  for (int k = 0; k < 3; ++k) {
    const float* ck = g.colour[k];
    const float* p = joint[3];
    float* jk = joint[k];
    for (int i = 0; i < n; ++i) jk[i] = ck[i] * p[i];
  }
  for (int k = 0; k < 4; ++k) window(joint[k], model[k]);
  const Planes& m = g.mean;
  const Planes& inv = g.inverse_covariance;
  RoutedLoop<FitWindows>(g.route)(m[0], m[1], m[2], inv[0], inv[1], inv[2], inv[3], inv[4], inv[5], model[0],
                                  model[1], model[2], model[3], n, joint[0], joint[1], joint[2], joint[3]);
  for (int k = 0; k < 4; ++k) window(joint[k], means + static_cast<size_t>(k) * n);
}

}  // namespace agronav::nn

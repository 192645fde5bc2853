#include "nn/kernels/guided_filter.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <ATen/Parallel.h>

#include "agronav/error.hpp"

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
// passes for 9 taps). Every loop runs over contiguous floats (vectorised).
class WindowMean {
 public:
  WindowMean(int h, int w, int radius)
      : h_(h), w_(w), r_(radius), length_(2 * radius + 1), padded_(w + 2 * radius), doubled_(padded_.size()),
        total_(w) {}

  void operator()(const float* in, float* out) {
    auto row = [&](int y) { return in + static_cast<size_t>(std::clamp(y, 0, h_ - 1)) * w_; };
    float* column_sum = padded_.data() + r_;
    std::fill(column_sum, column_sum + w_, 0.0f);
    for (int d = -r_; d <= r_; ++d) {
      const float* r = row(d);
      for (int x = 0; x < w_; ++x) column_sum[x] += r[x];
    }
    const float scale = 1.0f / static_cast<float>(length_ * length_);
    for (int y = 0; y < h_; ++y) {
      std::fill(padded_.begin(), padded_.begin() + r_, column_sum[0]);
      std::fill(padded_.begin() + r_ + w_, padded_.end(), column_sum[w_ - 1]);
      RowSums(out + static_cast<size_t>(y) * w_, scale);
      const float* enter = row(y + r_ + 1);
      const float* leave = row(y - r_);
      for (int x = 0; x < w_; ++x) column_sum[x] += enter[x] - leave[x];
    }
  }

 private:
  // out[x] = scale * (padded[x] + ... + padded[x + length - 1]).
  void RowSums(float* out, float scale) {
    std::fill(total_.begin(), total_.end(), 0.0f);
    std::copy(padded_.begin(), padded_.end(), doubled_.begin());  // sums of 1
    int offset = 0;
    for (int span = 1; span <= length_; span *= 2) {
      if (length_ & span) {  // this digit: the next `span` taps
        const float* d = doubled_.data() + offset;
        for (int x = 0; x < w_; ++x) total_[x] += d[x];
        offset += span;
      }
      if (span * 2 > length_) break;
      const int n = static_cast<int>(padded_.size()) - 2 * span + 1;  // sums of 2 span that stay inside
      float* d = doubled_.data();
      for (int x = 0; x < n; ++x) d[x] += d[x + span];
    }
    for (int x = 0; x < w_; ++x) out[x] = total_[x] * scale;
  }

  int h_, w_, r_, length_;
  std::vector<float> padded_, doubled_, total_;
};

// The inverse of each window's regularised colour covariance, from the
// window means of the colour (m) and of its products (r): the adjugate over
// the determinant (positive definite: eps > 0). Plain arrays, so that the
// loop vectorises.
void InvertCovariances(const float* __restrict m0, const float* __restrict m1, const float* __restrict m2,
                       const float* __restrict r00, const float* __restrict r01, const float* __restrict r02,
                       const float* __restrict r11, const float* __restrict r12, const float* __restrict r22, float e,
                       int n, float* __restrict i00, float* __restrict i01, float* __restrict i02,
                       float* __restrict i11, float* __restrict i12, float* __restrict i22) {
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

// Each window's least-squares fit of the map on the colour: a = inverse
// covariance x (mean(colour x map) - mean(colour) mean(map)), b = mean(map) -
// a . mean(colour).
void FitWindows(const float* __restrict m0, const float* __restrict m1, const float* __restrict m2,
                const float* __restrict i00, const float* __restrict i01, const float* __restrict i02,
                const float* __restrict i11, const float* __restrict i12, const float* __restrict i22,
                const float* __restrict mean_cp0, const float* __restrict mean_cp1, const float* __restrict mean_cp2,
                const float* __restrict mean_p, int n, float* __restrict a0, float* __restrict a1,
                float* __restrict a2, float* __restrict b) {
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

}  // namespace

// The guide's colour (3 planes, in [0, 1]), its window means (3) and the
// inverse of its regularised window covariance (6: the symmetric 3x3's upper
// triangle, row by row).
struct GuidedFilter::Guide {
  int radius;
  Planes colour, mean, inverse_covariance;
  Guide(const cv::Mat& bgr, int radius, double eps);
};

GuidedFilter::Guide::Guide(const cv::Mat& bgr, int window_radius, double eps)
    : radius(window_radius),
      colour(Use::kColour, 3, bgr.rows, bgr.cols),
      mean(Use::kMean, 3, bgr.rows, bgr.cols),
      inverse_covariance(Use::kInverseCovariance, 6, bgr.rows, bgr.cols) {
  const int radius = window_radius;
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
    WindowMean window(h, w, radius);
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
    InvertCovariances(mean[0] + i, mean[1] + i, mean[2] + i, correlation[0] + i, correlation[1] + i,
                      correlation[2] + i, correlation[3] + i, correlation[4] + i, correlation[5] + i,
                      static_cast<float>(eps), static_cast<int>((end - begin) * w), inverse_covariance[0] + i,
                      inverse_covariance[1] + i, inverse_covariance[2] + i, inverse_covariance[3] + i,
                      inverse_covariance[4] + i, inverse_covariance[5] + i);
  });
}

GuidedFilter::GuidedFilter(const cv::Mat& guide, int radius, double eps) {
  if (guide.type() != CV_8UC3 || guide.empty())
    throw InputError("guided filter: the guide must be a non-empty 8-bit 3-channel image");
  if (radius < 1 || !(eps > 0))
    throw ConfigError("guided filter: radius must be >= 1 and eps > 0 (radius " + std::to_string(radius) + ", eps " +
                      std::to_string(eps) + ")");
  guide_ = std::make_unique<Guide>(guide, radius, eps);
}

GuidedFilter::~GuidedFilter() = default;

void GuidedFilter::Apply(cv::Mat& map) const {
  const Guide& g = *guide_;
  const int h = g.colour.h, w = g.colour.w, n = h * w;
  if (map.type() != CV_32FC1 || map.rows != h || map.cols != w)
    throw InputError("guided filter: the map must be CV_32FC1 of the guide's size");
  WindowMean window(h, w, g.radius);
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
  FitWindows(m[0], m[1], m[2], inv[0], inv[1], inv[2], inv[3], inv[4], inv[5], model[0], model[1], model[2], model[3],
             n, joint[0], joint[1], joint[2], joint[3]);
  // q = mean(a) . colour + mean(b).
  for (int k = 0; k < 4; ++k) window(joint[k], model[k]);
  const float *c0 = g.colour[0], *c1 = g.colour[1], *c2 = g.colour[2];
  const float *a0 = model[0], *a1 = model[1], *a2 = model[2], *b = model[3];
  for (int y = 0; y < h; ++y) {
    float* q = map.ptr<float>(y);
    const int row = y * w;
    for (int x = 0; x < w; ++x)
      q[x] = a0[row + x] * c0[row + x] + a1[row + x] * c1[row + x] + a2[row + x] * c2[row + x] + b[row + x];
  }
}

}  // namespace agronav::nn

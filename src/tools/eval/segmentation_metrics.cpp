#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "agronav/error.hpp"
#include "agronav/tools/metrics.hpp"

namespace agronav {

ConfusionMatrix::ConfusionMatrix(int num_classes) : n_(num_classes), counts_(num_classes * num_classes, 0) {
  assert(num_classes > 0 && num_classes < 255);
}

void ConfusionMatrix::Add(const cv::Mat& prediction, const cv::Mat& labels, std::uint8_t ignore) {
  if (prediction.type() != CV_8UC1 || labels.type() != CV_8UC1 || prediction.size() != labels.size())
    throw InputError("confusion matrix needs two 8-bit single-channel masks of one size");
  for (int y = 0; y < labels.rows; ++y) {
    const auto* p = prediction.ptr<std::uint8_t>(y);
    const auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == ignore) continue;
      if (l[x] >= n_ || p[x] >= n_)
        throw InputError("label " + std::to_string(l[x]) + " / prediction " + std::to_string(p[x]) + " at (" +
                         std::to_string(x) + ", " + std::to_string(y) + ") is not one of the " + std::to_string(n_) +
                         " classes");
      ++counts_[l[x] * n_ + p[x]];
    }
  }
}

void ConfusionMatrix::Merge(const ConfusionMatrix& other) {
  assert(other.n_ == n_);
  for (size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

std::vector<double> ConfusionMatrix::IoU() const {
  std::vector<double> iou(n_);
  for (int c = 0; c < n_; ++c) {
    long long tp = count(c, c), fp = 0, fn = 0;
    for (int o = 0; o < n_; ++o) {
      if (o == c) continue;
      fp += count(o, c);
      fn += count(c, o);
    }
    const long long union_ = tp + fp + fn;
    iou[c] = union_ ? static_cast<double>(tp) / union_ : std::numeric_limits<double>::quiet_NaN();
  }
  return iou;
}

double ConfusionMatrix::MeanIoU() const {
  double sum = 0;
  int present = 0;
  for (double v : IoU())
    if (!std::isnan(v)) {
      sum += v;
      ++present;
    }
  return present ? sum / present : std::numeric_limits<double>::quiet_NaN();
}

double ConfusionMatrix::PixelAccuracy() const {
  long long correct = 0, total = 0;
  for (int t = 0; t < n_; ++t)
    for (int p = 0; p < n_; ++p) {
      total += count(t, p);
      if (t == p) correct += count(t, p);
    }
  return total ? static_cast<double>(correct) / total : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace agronav

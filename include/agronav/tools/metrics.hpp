// The metrics of the Agronav and Deep Hough Transform papers, as pure
// functions (algorithms.md, section 5).
//
//   segmentation   confusion matrix -> per-class IoU, mIoU, pixel accuracy
//   semantic lines EA-score, maximum matching per threshold, P / R / F summed
//                  over the data set at tau = 0.01 .. 0.99, their means, F@0.95
//   centerline     lateral offset and heading errors (median, mean, p95)
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"
#include "agronav/lane.hpp"

namespace agronav {

// ---- segmentation ----

// Not thread-safe: Add accumulates; merge per-thread matrices instead.
class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(int num_classes);

  // Adds a prediction and its labels (CV_8UC1, one size). Labels equal to
  // `ignore` are skipped; a label or prediction >= num_classes (other than
  // ignore) throws InputError.
  void Add(const cv::Mat& prediction, const cv::Mat& labels, std::uint8_t ignore = 255);
  void Merge(const ConfusionMatrix& other);

  int num_classes() const { return n_; }
  // count(label = truth, prediction = predicted)
  long long count(int truth, int predicted) const { return counts_[truth * n_ + predicted]; }

  // TP / (TP + FP + FN) per class; NaN when the class is neither labelled nor predicted.
  std::vector<double> IoU() const;
  // Mean IoU over the classes whose IoU is defined (the "present" classes).
  double MeanIoU() const;
  // Correct pixels over labelled (non-ignored) pixels.
  double PixelAccuracy() const;

 private:
  int n_;
  std::vector<long long> counts_;
};

// ---- semantic lines ----

inline constexpr int kEaThresholds = 99;  // tau_k = k / 100, k = 1..99

struct EaOptions {
  // Map both line sets into the 400x400 frame of the DHT protocol before
  // scoring (the published numbers); otherwise score in the image's own
  // pixels, normalizing distances by max(H, W).
  bool frame400 = true;
};

// EA-score of two lines in one frame of size `frame` (section 5):
// (S_theta * S_d)^2 with S_d from the distance of the endpoint midpoints
// divided by max(H, W).
double EaScore(const Line& a, const Line& b, ImageSize frame);

// Size of a maximum matching in the bipartite graph edges[i][j] (i: predictions).
int MaximumMatching(const std::vector<std::vector<char>>& edges);

// TP / FP / FN per threshold, summed over images.
struct LineCounts {
  std::array<long long, kEaThresholds> tp{}, fp{}, fn{};
  void Merge(const LineCounts& other);
};

// Counts of one image: lines in the image's pixels (`size`); degenerate lines
// (both endpoints equal) are dropped first.
LineCounts CountLineMatches(const std::vector<Line>& predicted, const std::vector<Line>& truth, ImageSize size,
                            const EaOptions& options = {});

struct LineMetrics {
  std::array<double, kEaThresholds> precision{}, recall{}, f{};
  double mean_precision = 0, mean_recall = 0, mean_f = 0;  // the papers' "Avg. P/R/F"
  double f_at_95 = 0;
};

// P = TP / (TP + FP) (0 without predictions), R = TP / (TP + FN) (0 without
// truth), F = 2PR / (P + R + 1e-6) as the DHT test scripts; means over the 99
// thresholds.
LineMetrics LineMetricsFrom(const LineCounts& counts);

// ---- centerline ----

struct CenterlineError {
  double offset_px = 0;   // predicted minus true lane-centre x at the bottom row
  double offset = 0;      // the same over the image width
  double heading_deg = 0; // predicted minus true heading
};

// Errors of a predicted lane against a true one (both in one image's pixels).
CenterlineError CenterlineErrorOf(const Steering& predicted, const Steering& truth);

struct Summary {
  double median = 0, mean = 0, p95 = 0;
  long long count = 0;
};
// Of absolute values; p95 by linear interpolation between order statistics.
Summary SummarizeAbsolute(std::vector<double> values);

}  // namespace agronav

#include "agronav/hough_space.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace agronav {

std::vector<Line> LinesToGridImage(const std::vector<Line>& lines, ImageSize size, const HoughGrid& grid) {
  auto map = [](double v, int extent, int target) {
    const double clamped = std::clamp(v, 0.0, extent - 1.0);
    return std::nearbyint(clamped * target / extent);  // half to even, as numpy's round
  };
  std::vector<Line> out;
  for (const Line& l : lines) {
    const Line scaled{{map(l.p1.x, size.width, grid.image.width), map(l.p1.y, size.height, grid.image.height)},
                      {map(l.p2.x, size.width, grid.image.width), map(l.p2.y, size.height, grid.image.height)}};
    if (scaled.p1.x != scaled.p2.x || scaled.p1.y != scaled.p2.y) out.push_back(scaled);
  }
  return out;
}

cv::Mat HoughLabelMap(const std::vector<Line>& grid_lines, const HoughGrid& grid) {
  cv::Mat map = cv::Mat::zeros(grid.numangle, grid.numrho, CV_32F);
  for (const Line& line : grid_lines) {
    const HoughBin bin = LineToBin(line, grid);
    // A line through the image always lands inside; a far-off one is no target.
    if (bin.theta >= 0 && bin.theta < grid.numangle && bin.rho >= 0 && bin.rho < grid.numrho)
      map.at<float>(bin.theta, bin.rho) += 1.0f;
  }
  // sigma 0 with a 5x5 kernel: OpenCV's fixed binomial table, as the reference.
  cv::GaussianBlur(map, map, cv::Size(5, 5), 0, 0, cv::BORDER_REFLECT_101);
  double max = 0;
  cv::minMaxLoc(map, nullptr, &max);
  if (max > 0) map /= max;
  return map;
}

Line FlipHorizontally(const Line& line, int width) {
  return {{width - 1 - line.p1.x, line.p1.y}, {width - 1 - line.p2.x, line.p2.y}};
}

std::vector<HoughPeak> HoughPeaks(const cv::Mat& probability, double threshold) {
  assert(probability.type() == CV_32F);
  const cv::Mat mask = probability > threshold;
  cv::Mat labels;
  const int count = cv::connectedComponents(mask, labels, 4, CV_32S);
  struct Accumulator {
    int first = -1;  // raster index of the first pixel
    double sum_row = 0, sum_col = 0, score = 0;
    int pixels = 0;
  };
  std::vector<Accumulator> acc(static_cast<size_t>(count));
  for (int r = 0; r < labels.rows; ++r)
    for (int c = 0; c < labels.cols; ++c) {
      const int label = labels.at<int>(r, c);
      if (label == 0) continue;
      Accumulator& a = acc[label];
      if (a.first < 0) a.first = r * labels.cols + c;
      a.sum_row += r;
      a.sum_col += c;
      a.score = std::max(a.score, static_cast<double>(probability.at<float>(r, c)));
      ++a.pixels;
    }
  std::vector<const Accumulator*> order;
  for (int label = 1; label < count; ++label) order.push_back(&acc[label]);
  std::sort(order.begin(), order.end(), [](const Accumulator* a, const Accumulator* b) { return a->first < b->first; });
  std::vector<HoughPeak> peaks;
  for (const Accumulator* a : order) peaks.push_back({a->sum_row / a->pixels, a->sum_col / a->pixels, a->score, a->pixels});
  return peaks;
}

std::vector<ScoredLine> LinesFromHoughMap(const cv::Mat& probability, const HoughGrid& grid,
                                          const HoughDecodeOptions& options, ImageSize output) {
  std::vector<HoughPeak> peaks = HoughPeaks(probability, options.threshold);
  if (options.max_lines > 0 && static_cast<int>(peaks.size()) > options.max_lines) {
    std::stable_sort(peaks.begin(), peaks.end(), [](const HoughPeak& a, const HoughPeak& b) { return a.score > b.score; });
    peaks.resize(static_cast<size_t>(options.max_lines));
  }
  const bool rescale = output.width != grid.image.width || output.height != grid.image.height;
  std::vector<ScoredLine> lines;
  for (const HoughPeak& peak : peaks) {
    std::optional<Line> line = BinToLine(peak.theta, peak.rho, grid);
    if (line && rescale) line = RescaleLine(*line, grid.image, output);
    if (line) lines.push_back({*line, peak.score, {}});
  }
  return lines;
}

}  // namespace agronav

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/horizon.hpp"
#include "agronav/structure_rows.hpp"

namespace agronav {

void StructureRowOptions::Validate() const {
  if (!(max_vegetation_share >= 0 && max_vegetation_share <= 1))
    throw ConfigError("structure_rows.max_vegetation_share = " + std::to_string(max_vegetation_share) +
                      ": must be in [0, 1]");
  if (!(max_vegetation_share_first >= 0 && max_vegetation_share_first <= max_vegetation_share))
    throw ConfigError("structure_rows.max_vegetation_share_first = " + std::to_string(max_vegetation_share_first) +
                      ": must be in [0, max_vegetation_share]");
  if (!(window_fraction > 0 && window_fraction <= 0.5))
    throw ConfigError("structure_rows.window_fraction = " + std::to_string(window_fraction) + ": must be in (0, 0.5]");
  if (!(min_contrast >= 0 && min_contrast <= 3))
    throw ConfigError("structure_rows.min_contrast = " + std::to_string(min_contrast) + ": must be in [0, 3]");
  if (!(skip_fraction >= 0 && skip_fraction < 1))
    throw ConfigError("structure_rows.skip_fraction = " + std::to_string(skip_fraction) + ": must be in [0, 1)");
  if (!(row_contrast >= 0 && row_contrast < 1))
    throw ConfigError("structure_rows.row_contrast = " + std::to_string(row_contrast) + ": must be in [0, 1)");
  if (min_rows < 2 || max_rows < min_rows)
    throw ConfigError("structure_rows: min_rows (" + std::to_string(min_rows) + ") must be >= 2 and max_rows (" +
                      std::to_string(max_rows) + ") >= min_rows");
  if (!(min_alignment_gain >= 1 && min_alignment_gain <= 100))
    throw ConfigError("structure_rows.min_alignment_gain = " + std::to_string(min_alignment_gain) + ": must be in [1, 100]");
  if (!(min_separation_fraction > 0 && min_separation_fraction <= 0.5))
    throw ConfigError("structure_rows.min_separation_fraction = " + std::to_string(min_separation_fraction) +
                      ": must be in (0, 0.5]");
  if (!(along_smoothing >= 1 && along_smoothing <= 10))
    throw ConfigError("structure_rows.along_smoothing = " + std::to_string(along_smoothing) + ": must be in [1, 10]");
}

namespace {

// The horizon's row in every column, once for a whole image.
std::vector<double> HorizonRows(const Line& horizon, int columns) {
  std::vector<double> rows(columns);
  for (int x = 0; x < columns; ++x) rows[x] = HorizonRowAt(horizon, x);
  return rows;
}

}  // namespace

double VegetationShareBelow(const cv::Mat& labels, const Line& horizon) {
  const std::vector<double> horizon_rows = HorizonRows(horizon, labels.cols);
  long long ground = 0, vegetation = 0;
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (y <= horizon_rows[x]) continue;
      ++ground;
      vegetation += l[x] == adaptation::kVegetation;
    }
  }
  return ground ? double(vegetation) / ground : 0.0;
}

cv::Mat StructureMask(const cv::Mat& bgr, const Line& horizon, const StructureRowOptions& options) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("StructureMask: the frame must be a non-empty 8-bit BGR image");
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  // Sensor noise and soil grain are finer than a row: smoothed away first,
  // more along the rows than across.
  const double across = std::max(1.0, bgr.cols / 400.0);
  cv::GaussianBlur(grey, grey, cv::Size(0, 0), across, options.along_smoothing * across);
  cv::Mat mask(bgr.size(), CV_8UC1, cv::Scalar(0));
  // The horizon at the image's centre sets the depth of a row (a rolled
  // horizon tilts the rows' spacing less than it moves it).
  const double h = HorizonRowAt(horizon, 0.5 * (bgr.cols - 1));
  const double ground = (bgr.rows - 1) - h;
  if (ground <= 0) return mask;
  const std::vector<double> horizon_rows = HorizonRows(horizon, bgr.cols);
  const double bottom_window = options.window_fraction * bgr.cols;
  std::vector<double> sum(bgr.cols + 1), squares(bgr.cols + 1);
  for (int y = 0; y < bgr.rows; ++y) {
    const double depth = (y - h) / ground;  // 0 at the horizon, 1 at the bottom
    if (depth <= options.skip_fraction) continue;
    const int half = std::max(2, static_cast<int>(std::lround(0.5 * bottom_window * depth)));
    const auto* g = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      sum[x + 1] = sum[x] + g[x];
      squares[x + 1] = squares[x] + double(g[x]) * g[x];
    }
    auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int a = std::max(0, x - half), b = std::min(bgr.cols, x + half + 1);
      const double n = b - a, mean = (sum[b] - sum[a]) / n;
      const double variance = std::max(0.0, (squares[b] - squares[a]) / n - mean * mean);
      // A floor on the spread: flat ground (a grey wall, the sky's glare) has no rows.
      const double spread = std::max(2.0, std::sqrt(variance));
      if (y > horizon_rows[x] && g[x] > mean + options.min_contrast * spread) m[x] = 255;
    }
  }
  return mask;
}

}  // namespace agronav

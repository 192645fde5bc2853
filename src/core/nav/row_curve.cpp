#include "agronav/row_curve.hpp"

#include <cmath>

#include <cassert>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

struct Sample {
  double y, x, weight, spread;  // row, centroid, pixels, standard deviation of their x
};

// The centroid of the vegetation pixels of each row within `half` pixels of
// centre(y), from the bottom row up to where the centre leaves the image.
template <class Centre>
std::vector<Sample> RowCentres(const cv::Mat& vegetation, double half, int top, Centre&& centre) {
  std::vector<Sample> samples;
  for (int y = vegetation.rows - 1; y >= top; --y) {
    const double cx = centre(y);
    if (cx < 0 || cx > vegetation.cols - 1) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - half)));
    const int x1 = std::min(vegetation.cols - 1, static_cast<int>(std::ceil(cx + half)));
    const std::uint8_t* row = vegetation.ptr<std::uint8_t>(y);
    double sum = 0, squares = 0;
    int count = 0;
    for (int x = x0; x <= x1; ++x)
      if (row[x]) {
        sum += x;
        squares += double(x) * x;
        ++count;
      }
    if (count < 2) continue;
    const double mean = sum / count;
    samples.push_back({double(y), mean, double(count), std::sqrt(std::max(0.0, squares / count - mean * mean))});
  }
  return samples;
}

// Weighted least squares x = a + b y + c y^2, y scaled by the image height
// for conditioning.
std::optional<RowCurve> FitQuadratic(const std::vector<Sample>& samples, double height) {
  if (samples.size() < 3) return std::nullopt;
  cv::Mat A(static_cast<int>(samples.size()), 3, CV_64F), rhs(static_cast<int>(samples.size()), 1, CV_64F);
  for (int i = 0; i < A.rows; ++i) {
    const double w = std::sqrt(samples[i].weight), t = samples[i].y / height;
    A.at<double>(i, 0) = w;
    A.at<double>(i, 1) = w * t;
    A.at<double>(i, 2) = w * t * t;
    rhs.at<double>(i) = w * samples[i].x;
  }
  cv::Mat p;
  if (!cv::solve(A, rhs, p, cv::DECOMP_QR)) return std::nullopt;
  RowCurve curve;
  curve.a = p.at<double>(0);
  curve.b = p.at<double>(1) / height;
  curve.c = p.at<double>(2) / (height * height);
  return curve;
}

double MeanSpread(const std::vector<Sample>& samples) {
  double sum = 0;
  for (const Sample& s : samples) sum += s.spread;
  return sum / static_cast<double>(samples.size());
}

double Rms(const RowCurve& curve, const std::vector<Sample>& samples) {
  double sum = 0;
  for (const Sample& s : samples) sum += (curve.XAt(s.y) - s.x) * (curve.XAt(s.y) - s.x);
  return std::sqrt(sum / static_cast<double>(samples.size()));
}

}  // namespace

void RowCurveOptions::Validate() const {
  if (!(band_fraction > 0 && band_fraction < 0.25))
    throw ConfigError(fmt::format("curves.band_fraction = {}: must be in (0, 0.25)", band_fraction));
  if (min_rows < 3) throw ConfigError(fmt::format("curves.min_rows = {}: must be >= 3", min_rows));
  if (!(max_rms_fraction > 0)) throw ConfigError(fmt::format("curves.max_rms_fraction = {}: must be > 0", max_rms_fraction));
  if (!(max_spread_fraction > 0 && max_spread_fraction <= 1))
    throw ConfigError(fmt::format("curves.max_spread_fraction = {}: must be in (0, 1]", max_spread_fraction));
  if (step_px < 1) throw ConfigError(fmt::format("curves.step_px = {}: must be >= 1", step_px));
}

std::optional<RowCurve> FitRowCurve(const Line& line, const cv::Mat& vegetation, const RowCurveOptions& options) {
  assert(vegetation.type() == CV_8UC1);
  if (!options.enabled || std::abs(line.p2.y - line.p1.y) < 1e-9) return std::nullopt;
  const double half = std::max(2.0, options.band_fraction * vegetation.cols);
  const int top = static_cast<int>(std::floor(std::min(line.p1.y, line.p2.y)));
  // Around the line first, then around the first fit: a bending row leaves
  // the straight band where it bends most.
  std::vector<Sample> samples = RowCentres(vegetation, half, top, [&](int y) { return *XAtRow(line, y); });
  std::optional<RowCurve> curve = FitQuadratic(samples, vegetation.rows);
  if (!curve) return std::nullopt;
  samples = RowCentres(vegetation, half, top, [&](int y) { return curve->XAt(y); });
  curve = FitQuadratic(samples, vegetation.rows);
  if (!curve || static_cast<int>(samples.size()) < options.min_rows) return std::nullopt;
  if (Rms(*curve, samples) > options.max_rms_fraction * half) return std::nullopt;
  if (MeanSpread(samples) > options.max_spread_fraction * half) return std::nullopt;
  curve->top = samples.back().y;     // samples run bottom to top
  curve->bottom = samples.front().y;
  for (double y = curve->top; y < curve->bottom; y += options.step_px) curve->points.push_back({curve->XAt(y), y});
  curve->points.push_back({curve->XAt(curve->bottom), curve->bottom});
  return curve;
}

bool FollowCurves(const RowCurve& left, const RowCurve& right, ImageSize size, const LaneOptions& options,
                  LaneEstimate& estimate) {
  const double top = std::ceil(options.top_fraction * size.height);
  const double bottom = size.height - 1.0;
  // Both curves must cover the bottom third (give or take a few rows at the border).
  constexpr double kSlackPx = 4;
  if (std::max(left.top, right.top) > top + kSlackPx || std::min(left.bottom, right.bottom) < bottom - kSlackPx)
    return false;
  std::vector<Point> centre;
  for (double y = top; y < bottom; y += options.centerline_step_px)
    centre.push_back({(left.XAt(y) + right.XAt(y)) / 2, y});
  centre.push_back({(left.XAt(bottom) + right.XAt(bottom)) / 2, bottom});
  const std::optional<Steering> steering = SteeringFromCenterline(centre, size);
  if (!steering) return false;
  estimate.centerline = std::move(centre);
  estimate.steering = steering;
  return true;
}

}  // namespace agronav

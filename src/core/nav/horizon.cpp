#include "agronav/horizon.hpp"

#include <algorithm>
#include <cmath>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kColumns = 96;      // columns sampled across the image
constexpr int kGroundRun = 3;     // ground pixels in a row that end a column's sky
constexpr double kMaxSlope = 0.6;  // |dy/dx| of a horizon (a roll of about 31 degrees)

bool IsGround(std::uint8_t label) { return label == adaptation::kSoil || label == adaptation::kVegetation; }
bool StandsOnTheHorizon(std::uint8_t label) {
  return label == adaptation::kSky || label == adaptation::kOther || label == adaptation::kBuilding ||
         label == adaptation::kFence;
}

// The first row of the column's ground under sky seen from the top, or -1
// where the column does not start with sky (people and vehicles end it too).
int GroundTop(const cv::Mat& labels, int x) {
  bool sky = false;
  int run = 0;
  for (int y = 0; y < labels.rows; ++y) {
    const std::uint8_t label = labels.at<std::uint8_t>(y, x);
    if (IsGround(label)) {
      if (!sky) return -1;
      if (++run == kGroundRun) return y - kGroundRun + 1;
      continue;
    }
    if (!StandsOnTheHorizon(label)) return -1;
    run = 0;
    sky = sky || label == adaptation::kSky;
  }
  return -1;
}

struct Fit {
  double intercept = 0, slope = 0;  // y = intercept + slope * x
};

std::optional<Fit> LeastSquares(const std::vector<cv::Point2d>& points) {
  if (points.size() < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (const auto& p : points) mx += p.x, my += p.y;
  mx /= points.size(), my /= points.size();
  double sxx = 0, sxy = 0;
  for (const auto& p : points) sxx += (p.x - mx) * (p.x - mx), sxy += (p.x - mx) * (p.y - my);
  if (sxx <= 0) return std::nullopt;
  const double slope = sxy / sxx;
  return Fit{my - slope * mx, slope};
}

}  // namespace

double HorizonRowAt(const Line& horizon, double x) {
  const double dx = horizon.p2.x - horizon.p1.x;
  if (std::abs(dx) < 1e-9) return std::min(horizon.p1.y, horizon.p2.y);
  return horizon.p1.y + (x - horizon.p1.x) * (horizon.p2.y - horizon.p1.y) / dx;
}

void HorizonOptions::Validate() const {
  if (!(min_sky_columns > 0 && min_sky_columns <= 1))
    throw ConfigError("horizon.min_sky_columns = " + std::to_string(min_sky_columns) + ": must be in (0, 1]");
  if (!(min_depth_fraction >= 0 && min_depth_fraction < 1))
    throw ConfigError("horizon.min_depth_fraction = " + std::to_string(min_depth_fraction) + ": must be in [0, 1)");
  if (!(min_angle_deg >= 0 && min_angle_deg < 45))
    throw ConfigError("horizon.min_angle_deg = " + std::to_string(min_angle_deg) + ": must be in [0, 45)");
}

std::optional<Line> EstimateHorizon(const cv::Mat& labels, const HorizonOptions& options) {
  if (!options.enabled || labels.empty()) return std::nullopt;
  if (labels.type() != CV_8UC1) throw InputError("EstimateHorizon: labels must be 8-bit class indices");
  const int columns = std::min(kColumns, labels.cols);
  std::vector<cv::Point2d> points;
  for (int i = 0; i < columns; ++i) {
    const int x = static_cast<int>((i + 0.5) * labels.cols / columns);
    if (const int y = GroundTop(labels, x); y >= 0) points.emplace_back(x, y);
  }
  if (points.size() < std::max(2.0, options.min_sky_columns * columns)) return std::nullopt;
  // Columns far from the fit (a tree's crown, a mislabelled patch) are left
  // out, twice; the spread's floor keeps a clean straight edge's fit.
  std::optional<Fit> fit = LeastSquares(points);
  for (int round = 0; fit && round < 2; ++round) {
    std::vector<double> residuals;
    for (const auto& p : points) residuals.push_back(std::abs(p.y - fit->intercept - fit->slope * p.x));
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(2.0, 3.0 * 1.4826 * sorted[sorted.size() / 2]);
    std::vector<cv::Point2d> kept;
    for (size_t i = 0; i < points.size(); ++i)
      if (residuals[i] <= limit) kept.push_back(points[i]);
    if (kept.size() < std::max(2.0, options.min_sky_columns * columns)) return std::nullopt;
    points = std::move(kept);
    fit = LeastSquares(points);
  }
  if (!fit || std::abs(fit->slope) > kMaxSlope) return std::nullopt;
  const double right = labels.cols - 1;
  return Line{{0, fit->intercept}, {right, fit->intercept + fit->slope * right}};
}

std::vector<ScoredLine> KeepLinesBelowHorizon(const std::vector<ScoredLine>& lines, const std::optional<Line>& horizon,
                                              ImageSize size, const HorizonOptions& options) {
  if (!options.enabled || !horizon) return lines;
  const double horizon_angle = std::atan2(horizon->p2.y - horizon->p1.y, horizon->p2.x - horizon->p1.x);
  std::vector<ScoredLine> kept;
  for (const ScoredLine& l : lines) {
    const Point& low = l.line.p1.y >= l.line.p2.y ? l.line.p1 : l.line.p2;
    const double h = HorizonRowAt(*horizon, low.x);
    const double ground = (size.height - 1) - h;
    if (ground <= 0 || low.y - h < options.min_depth_fraction * ground) continue;
    double angle = std::atan2(l.line.p2.y - l.line.p1.y, l.line.p2.x - l.line.p1.x) - horizon_angle;
    angle = std::abs(std::remainder(angle, kPi));  // in [0, pi/2]
    if (angle * 180 / kPi < options.min_angle_deg) continue;
    kept.push_back(l);
  }
  return kept;
}

}  // namespace agronav

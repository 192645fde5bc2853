#include "agronav/lane.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

double TopRow(ImageSize size, const LaneOptions& options) {
  return std::ceil(options.top_fraction * size.height);
}

// x of the lane centre at row y (both boundaries are non-horizontal here).
double CentreAt(const LaneBoundaries& lane, double y) {
  return 0.5 * (*XAtRow(lane.left, y) + *XAtRow(lane.right, y));
}

// Whether a line can bound the lane: a real segment, not too tilted, and
// inside the image somewhere in the lane region.
bool Usable(const Line& line, ImageSize size, const LaneOptions& options) {
  const double dx = line.p2.x - line.p1.x, dy = line.p2.y - line.p1.y;
  if (std::hypot(dx, dy) < 1.0) return false;
  if (std::atan2(std::abs(dx), std::abs(dy)) * kDegPerRad > options.max_tilt_deg) return false;
  const double top = TopRow(size, options), bottom = size.height - 1.0;
  const double x_top = *XAtRow(line, top), x_bottom = *XAtRow(line, bottom);
  // The segment from (x_top, top) to (x_bottom, bottom) must meet [0, W-1].
  return std::max(x_top, x_bottom) >= 0 && std::min(x_top, x_bottom) <= size.width - 1.0;
}

}  // namespace

void LaneOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw ConfigError("lane." + field + " = " + std::to_string(value) + ": must be " + rule);
  };
  if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) fail("max_tilt_deg", max_tilt_deg, "in (0, 90)");
  if (!(top_fraction >= 0 && top_fraction < 1)) fail("top_fraction", top_fraction, "in [0, 1)");
  if (!(min_width_fraction >= 0 && min_width_fraction < 1))
    fail("min_width_fraction", min_width_fraction, "in [0, 1)");
  if (centerline_step_px < 1) fail("centerline_step_px", centerline_step_px, ">= 1");
  if (!(min_relative_score >= 0 && min_relative_score <= 1))
    fail("min_relative_score", min_relative_score, "in [0, 1]");
}

std::vector<Point> CenterlineFrom(const LaneBoundaries& lane, ImageSize size, const LaneOptions& options) {
  std::vector<Point> points;
  const int top = static_cast<int>(TopRow(size, options));
  const int bottom = size.height - 1;
  for (int y = top; y < bottom; y += options.centerline_step_px) points.push_back({CentreAt(lane, y), double(y)});
  points.push_back({CentreAt(lane, bottom), double(bottom)});
  return points;
}

Steering SteeringFrom(const LaneBoundaries& lane, ImageSize size, const LaneOptions& options) {
  const double bottom = size.height - 1.0;
  const double top = std::min(TopRow(size, options), bottom - 1.0);
  const double x_bottom = CentreAt(lane, bottom);
  const double x_top = CentreAt(lane, top);
  Steering steering;
  steering.offset_px = x_bottom - size.width / 2.0;
  steering.offset = steering.offset_px / size.width;
  steering.heading_deg = std::atan2(x_top - x_bottom, bottom - top) * kDegPerRad;
  return steering;
}

double LaneWidth(const LaneBoundaries& lane, ImageSize size) {
  const double bottom = size.height - 1.0;
  const auto left = XAtRow(lane.left, bottom), right = XAtRow(lane.right, bottom);
  return left && right ? (*right - *left) / size.width : 0.0;
}

std::vector<LaneBoundaries> SplitLane(const LaneBoundaries& lane, ImageSize size, int parts) {
  assert(parts >= 1);
  // Two rows fix each cut's line (a share of the span is linear in y): the
  // top and the bottom of the image.
  const double top = 0, bottom = size.height - 1.0;
  const auto lt = XAtRow(lane.left, top), rt = XAtRow(lane.right, top);
  const auto lb = XAtRow(lane.left, bottom), rb = XAtRow(lane.right, bottom);
  if (!lt || !rt || !lb || !rb) return {};
  const auto cut = [&](int i) {
    const double share = static_cast<double>(i) / parts;
    return Line{{*lt + share * (*rt - *lt), top}, {*lb + share * (*rb - *lb), bottom}};
  };
  std::vector<LaneBoundaries> lanes;
  for (int i = 0; i < parts; ++i) lanes.push_back({cut(i), cut(i + 1)});
  return lanes;
}

std::optional<Steering> SteeringFromCenterline(const std::vector<Point>& points, ImageSize size) {
  if (points.size() < 2) return std::nullopt;
  double my = 0, mx = 0;
  for (const Point& p : points) {
    mx += p.x;
    my += p.y;
  }
  mx /= points.size();
  my /= points.size();
  double syy = 0, sxy = 0;
  for (const Point& p : points) {
    syy += (p.y - my) * (p.y - my);
    sxy += (p.y - my) * (p.x - mx);
  }
  if (syy <= 0) return std::nullopt;
  const double slope = sxy / syy;  // dx / dy
  Steering s;
  s.offset_px = mx + slope * (size.height - 1.0 - my) - size.width / 2.0;
  s.offset = s.offset_px / size.width;
  s.heading_deg = std::atan(-slope) * kDegPerRad;
  return s;
}

namespace {

struct AtBottom {
  double x;
  const Line* line;
};

// The lines that can bound a lane (Usable, strong enough against the best
// usable one), by their x at the bottom row; of lines at the same x, the
// first given. `usable` counts them all.
std::vector<AtBottom> LinesAtBottom(const std::vector<ScoredLine>& lines, ImageSize size, const LaneOptions& options,
                                    int& usable) {
  double best_score = -std::numeric_limits<double>::infinity();
  for (const ScoredLine& candidate : lines)
    if (Usable(candidate.line, size, options)) best_score = std::max(best_score, candidate.score);
  const double min_score = options.min_relative_score * best_score;
  std::vector<AtBottom> at;
  for (const ScoredLine& candidate : lines)
    if (Usable(candidate.line, size, options) && candidate.score >= min_score)
      at.push_back({*XAtRow(candidate.line, size.height - 1.0), &candidate.line});
  usable = static_cast<int>(at.size());
  std::stable_sort(at.begin(), at.end(), [](const AtBottom& a, const AtBottom& b) { return a.x < b.x; });
  at.erase(std::unique(at.begin(), at.end(), [](const AtBottom& a, const AtBottom& b) { return a.x == b.x; }), at.end());
  return at;
}

// Why two neighbouring lines make no lane (too narrow, crossing in the lane
// region); empty when they make one.
std::string PairProblem(const AtBottom& left, const AtBottom& right, ImageSize size, const LaneOptions& options) {
  const double width = right.x - left.x;
  const double min_width = options.min_width_fraction * size.width;
  if (width < min_width)
    return "lane too narrow: " + std::to_string(static_cast<int>(width)) + " px at the bottom row (minimum " +
           std::to_string(static_cast<int>(std::ceil(min_width))) + " px)";
  const double bottom = size.height - 1.0;
  if (const auto cross = Intersection(*left.line, *right.line); cross && cross->y >= TopRow(size, options) && cross->y <= bottom)
    return "lane boundaries cross at row " + std::to_string(static_cast<int>(cross->y)) + ", inside the lane region";
  return "";
}

}  // namespace

LaneEstimate EstimateLane(const std::vector<ScoredLine>& lines, ImageSize size, const LaneOptions& options) {
  LaneEstimate estimate;
  if (lines.empty()) {
    estimate.reason = "no lines detected";
    return estimate;
  }
  int usable = 0;
  const std::vector<AtBottom> at = LinesAtBottom(lines, size, options, usable);
  // The nearest line on each side of the bottom centre (one at the centre is the right one).
  const auto right = std::find_if(at.begin(), at.end(), [&](const AtBottom& a) { return a.x >= size.width / 2.0; });
  if (right == at.begin() || right == at.end()) {
    estimate.reason = "no usable line " + std::string(right == at.begin() ? "left" : "right") + " of the bottom centre (" +
                      std::to_string(lines.size()) + " lines, " + std::to_string(usable) + " usable)";
    return estimate;
  }
  const auto left = right - 1;
  if (std::string problem = PairProblem(*left, *right, size, options); !problem.empty()) {
    estimate.reason = std::move(problem);
    return estimate;
  }
  // Parallel boundaries (a camera looking straight down) are a valid lane.
  const LaneBoundaries lane{*left->line, *right->line};
  estimate.status = LaneStatus::kOk;
  estimate.lane = lane;
  estimate.centerline = CenterlineFrom(lane, size, options);
  estimate.steering = SteeringFrom(lane, size, options);
  return estimate;
}

std::vector<LaneBoundaries> NeighbouringLanes(const std::vector<ScoredLine>& lines, ImageSize size,
                                              const LaneOptions& options) {
  int usable = 0;
  const std::vector<AtBottom> at = LinesAtBottom(lines, size, options, usable);
  std::vector<LaneBoundaries> lanes;
  for (size_t i = 1; i < at.size(); ++i)
    if (PairProblem(at[i - 1], at[i], size, options).empty()) lanes.push_back({*at[i - 1].line, *at[i].line});
  return lanes;
}

}  // namespace agronav

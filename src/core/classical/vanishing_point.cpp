#include "agronav/vanishing_point.hpp"

#include <array>
#include <cmath>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

using Homogeneous = std::array<double, 3>;

Homogeneous Cross(const Homogeneous& a, const Homogeneous& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// A line or a point in coordinates scaled to the image (centre 0, half
// diagonal 1), so that the products stay well conditioned.
struct Frame {
  double cx, cy, scale;
  Homogeneous PointOf(const Point& p) const { return {(p.x - cx) / scale, (p.y - cy) / scale, 1}; }
};

// The point of a line nearest the vehicle (lowest in the image) and its unit direction.
struct Anchor {
  Point at;
  double ux, uy;
};

Anchor AnchorOf(const Line& l) {
  const Point& low = l.p1.y >= l.p2.y ? l.p1 : l.p2;
  const double dx = l.p2.x - l.p1.x, dy = l.p2.y - l.p1.y, n = std::hypot(dx, dy);
  return {low, dx / n, dy / n};
}

// The angle between the line's direction and the way from its anchor to the
// point `h` (homogeneous, in image pixels scaled by `frame`), in degrees.
double Deviation(const Anchor& a, const Homogeneous& h, const Frame& frame, bool at_infinity) {
  double vx, vy;
  if (at_infinity) {
    vx = h[0];
    vy = h[1];
  } else {
    vx = (h[0] / h[2]) * frame.scale + frame.cx - a.at.x;
    vy = (h[1] / h[2]) * frame.scale + frame.cy - a.at.y;
  }
  const double n = std::hypot(vx, vy);
  if (n < 1e-9) return 0;  // the point is on the anchor itself
  const double cosine = std::min(1.0, std::abs(a.ux * vx + a.uy * vy) / n);
  return std::acos(cosine) * 180.0 / M_PI;
}

}  // namespace

void VanishingPointOptions::Validate() const {
  if (!(tolerance_deg > 0 && tolerance_deg < 45))
    throw ConfigError(fmt::format("vanishing_point.tolerance_deg = {}: must be in (0, 45)", tolerance_deg));
  if (!(max_row_fraction > 0 && max_row_fraction <= 1))
    throw ConfigError(fmt::format("vanishing_point.max_row_fraction = {}: must be in (0, 1]", max_row_fraction));
  if (min_lines < 2) throw ConfigError(fmt::format("vanishing_point.min_lines = {}: must be >= 2", min_lines));
}

VanishingPointFit FitVanishingPoint(const std::vector<ScoredLine>& lines, ImageSize size,
                                    const VanishingPointOptions& options) {
  VanishingPointFit all;
  all.lines = lines;
  if (!options.enabled || static_cast<int>(lines.size()) < options.min_lines) return all;
  const Frame frame{(size.width - 1) / 2.0, (size.height - 1) / 2.0, 0.5 * std::hypot(size.width, size.height)};
  std::vector<Homogeneous> homogeneous;
  std::vector<Anchor> anchors;
  for (const ScoredLine& l : lines) {
    homogeneous.push_back(Cross(frame.PointOf(l.line.p1), frame.PointOf(l.line.p2)));
    anchors.push_back(AnchorOf(l.line));
  }
  // A point at infinity when its w is below this share of its length: the
  // two lines are parallel within about 0.06 degrees over the image.
  constexpr double kInfinity = 1e-3;
  double best_support = 0, best_deviation = 0;
  int best_count = 0;
  std::vector<bool> best_agree;
  Homogeneous best{};
  bool best_infinite = false;
  for (size_t i = 0; i < lines.size(); ++i)
    for (size_t j = i + 1; j < lines.size(); ++j) {
      const Homogeneous h = Cross(homogeneous[i], homogeneous[j]);
      const double n = std::hypot(h[0], h[1], h[2]);
      if (n < 1e-12) continue;  // the same line twice
      const bool infinite = std::abs(h[2]) < kInfinity * n;
      if (!infinite && (h[1] / h[2]) * frame.scale + frame.cy > options.max_row_fraction * size.height) continue;
      std::vector<bool> agree(lines.size());
      double support = 0, deviation = 0;
      int count = 0;
      for (size_t k = 0; k < lines.size(); ++k) {
        const double d = Deviation(anchors[k], h, frame, infinite);
        if (d > options.tolerance_deg) continue;
        agree[k] = true;
        support += lines[k].score;
        deviation += d;
        ++count;
      }
      // More score wins; then more lines; then the tighter fit.
      const bool better = support > best_support + 1e-12 ||
                          (std::abs(support - best_support) <= 1e-12 &&
                           (count > best_count || (count == best_count && deviation < best_deviation)));
      if (count >= 2 && better) {
        best_support = support;
        best_count = count;
        best_deviation = deviation;
        best_agree = agree;
        best = h;
        best_infinite = infinite;
      }
    }
  if (best_count < 2) return all;
  VanishingPointFit fit;
  for (size_t k = 0; k < lines.size(); ++k)
    if (best_agree[k]) fit.lines.push_back(lines[k]);
  fit.support = best_support;
  fit.parallel = best_infinite;
  if (!best_infinite)
    fit.point = Point{(best[0] / best[2]) * frame.scale + frame.cx, (best[1] / best[2]) * frame.scale + frame.cy};
  return fit;
}

}  // namespace agronav

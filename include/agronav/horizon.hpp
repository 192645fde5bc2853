// The horizon of a ground view, from the frame's classes, and the rule it
// gives every row and lane line: a line on the ground heads from near the
// vehicle (below) towards the horizon, so a line that stays at or above the
// horizon (the sky / field edge, a tree line, the top of a hedge) or runs
// along it is never a row or a lane boundary. No torch here.
//
//   std::optional<Line> horizon = EstimateHorizon(labels, {});   // adaptation classes
//   lines = KeepLinesBelowHorizon(lines, horizon, size, {});
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "agronav/geometry.hpp"

namespace agronav {

struct HorizonOptions {
  bool enabled = true;
  // The share of the columns that must see sky above the ground for a
  // horizon to be reported, in (0, 1].
  double min_sky_columns = 0.25;
  // A kept line's lowest point lies at least this share of the ground's
  // height (from the horizon down to the image's bottom) below the horizon,
  // in [0, 1).
  double min_depth_fraction = 0.25;
  // and the line meets the horizon at an angle of at least this (degrees,
  // in [0, 45)).
  double min_angle_deg = 8.0;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

// The boundary between the sky (with whatever stands on the horizon: the
// classes other, building, fence) and the ground (soil, vegetation), fitted
// as one straight image line from border to border over the columns that
// see sky above ground, with outlying columns (a tree, a person against the
// sky) left out. Nothing when too few columns see sky: a camera looking
// down at its field, where every line is on the ground.
std::optional<Line> EstimateHorizon(const cv::Mat& labels, const HorizonOptions& options);

// The horizon's image row at column x (the infinite line through it). A
// horizon is never vertical (EstimateHorizon bounds its slope); for one that
// is, its higher end.
double HorizonRowAt(const Line& horizon, double x);

// The lines the horizon rule keeps, in their order; all of them without a
// horizon.
std::vector<ScoredLine> KeepLinesBelowHorizon(const std::vector<ScoredLine>& lines, const std::optional<Line>& horizon,
                                              ImageSize size, const HorizonOptions& options);

}  // namespace agronav

// The geometry a field obeys: in a ground view the crop rows of one field
// (and the lane's crop / soil edges) meet at one vanishing point; in an
// aerial view they are parallel (the point at infinity). Detected lines
// that disagree with the point most of the score agrees on are dropped, so
// that a stray line crossing the rows below the horizon cannot bound the
// lane. No torch here.
//
//   VanishingPointFit fit = FitVanishingPoint(lines, {640, 360}, {});
//   lane = EstimateLane(fit.lines, ...);
#pragma once

#include <optional>
#include <vector>

#include "agronav/geometry.hpp"

namespace agronav {

struct VanishingPointOptions {
  bool enabled = true;
  // A line agrees with a point when, from its lowest point in the image, it
  // heads for the point within this angle (degrees, in (0, 45)).
  double tolerance_deg = 3.0;
  // Rows meet above the vehicle: a point below this share of the image height
  // (lines crossing in the near field) is not a vanishing point. In (0, 1].
  double max_row_fraction = 0.5;
  // Fewer candidates than this are kept as they are: two lines always meet.
  int min_lines = 3;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

struct VanishingPointFit {
  std::vector<ScoredLine> lines;  // the lines that agree, in their input order
  std::optional<Point> point;     // the vanishing point, when finite
  bool parallel = false;          // the lines agree on a direction (a point at infinity)
  double support = 0;             // the agreeing lines' summed score
};

// The point (finite or at infinity) of the most summed score among the
// pairwise intersections of the lines, and the lines that agree with it.
// With fewer than min_lines lines, or no point that two lines agree on, every
// line is kept and no point is reported.
VanishingPointFit FitVanishingPoint(const std::vector<ScoredLine>& lines, ImageSize size,
                                    const VanishingPointOptions& options);

}  // namespace agronav

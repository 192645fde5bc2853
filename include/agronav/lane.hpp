// Lane boundaries, the centerline between them, and the steering signal.
//
// From any set of detected lines (crop/soil boundaries or crop-row centre
// lines) the lane is the pair that brackets the bottom centre of the image:
// the nearest usable line on each side of it at the bottom row, among the
// lines strong enough against the frame's strongest (min_relative_score). The
// centerline is the midpoint of the two lines on each row of the bottom third
// (the paper's definition). Steering, in image terms:
//
//   offset_px   = x of the lane centre at the bottom row - W / 2
//                 (> 0: the lane centre lies right of the image centre, so
//                 the vehicle is left of the lane and should steer right);
//   offset      = offset_px / W;
//   heading_deg = angle of the centerline, followed up the image, from the
//                 image's vertical axis (> 0: the lane heads to the right).
//
// Anything that prevents a lane (too few lines, boundaries crossing in the
// lane region, a lane too narrow) is a kNoLane status with a reason.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "agronav/geometry.hpp"

namespace agronav {

struct LaneOptions {
  // Lines tilted further than this from the image vertical are not lane
  // boundaries (horizon, headland, tramline crossings). Degrees in (0, 90).
  double max_tilt_deg = 75.0;
  // The centerline and the "lane region" span rows [top_fraction * H, H - 1].
  double top_fraction = 2.0 / 3.0;
  // The lane must be at least this share of the image width at the bottom row.
  double min_width_fraction = 0.03;
  // Row step of the centerline's points, pixels (>= 1).
  int centerline_step_px = 1;
  // A line bounds the lane only if its score is at least this share of the
  // best usable line's score: a weak response between two rows (the soil of
  // the lane itself) must not stand in for the row. 0: every line. [0, 1].
  double min_relative_score = 0.0;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

struct LaneBoundaries {
  Line left;
  Line right;
};

struct Steering {
  double offset_px = 0;
  double offset = 0;
  double heading_deg = 0;
};

enum class LaneStatus { kOk, kNoLane };

struct LaneEstimate {
  LaneStatus status = LaneStatus::kNoLane;
  std::string reason;  // why there is no lane; empty when kOk
  std::optional<LaneBoundaries> lane;
  std::vector<Point> centerline;  // bottom third, top to bottom
  std::optional<Steering> steering;
};

// The whole stage: boundary selection, centerline, steering.
LaneEstimate EstimateLane(const std::vector<ScoredLine>& lines, ImageSize size, const LaneOptions& options);

// Every lane the lines make, left to right: each two neighbouring lines at
// the bottom row among those EstimateLane would take, where they make a lane
// (wide enough, not crossing in the lane region). EstimateLane's lane is the
// one of them around the bottom centre.
std::vector<LaneBoundaries> NeighbouringLanes(const std::vector<ScoredLine>& lines, ImageSize size,
                                              const LaneOptions& options);

// Midpoints of the two boundaries on each row of the bottom third.
std::vector<Point> CenterlineFrom(const LaneBoundaries& lane, ImageSize size, const LaneOptions& options);

// Offset and heading of the lane (see the file comment for the conventions).
Steering SteeringFrom(const LaneBoundaries& lane, ImageSize size, const LaneOptions& options);

// The lane's width at the bottom row, a fraction of the image width (0 for
// a horizontal boundary, which has no width there).
double LaneWidth(const LaneBoundaries& lane, ImageSize size);

// The lane cut into `parts` (>= 1) lanes side by side, left to right: on
// every image row its two boundaries' span in equal shares. The lanes
// between rows equally spaced on flat ground, seen by a camera without
// roll (each image row a line of one depth): a lane of several rows'
// spacing whose inner rows the detector missed. Nothing where a boundary
// is horizontal.
std::vector<LaneBoundaries> SplitLane(const LaneBoundaries& lane, ImageSize size, int parts);

// The same from centerline points (a least-squares line x = a + b y through
// them); nothing for fewer than two distinct rows.
std::optional<Steering> SteeringFromCenterline(const std::vector<Point>& points, ImageSize size);

}  // namespace agronav

// Curved rows: a detected row line refined to the curve its row's pixels
// follow, x = a + b y + c y^2 in the image (the image of a gently bending
// ground row, X = x0 + k Y^2, is close to a low-order curve over the near
// field). The line stays the straight chord; the curve adds a polyline, and
// the lane's centerline and steering follow the curves where both lane
// lines have one. No torch here.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"
#include "agronav/lane.hpp"

namespace agronav {

struct RowCurveOptions {
  bool enabled = true;
  // Half width of the band around the line (then the curve) whose
  // vegetation pixels are the row's, as a share of the image width.
  double band_fraction = 0.03;
  // Rows of the image with row pixels needed for a curve (else the line stays straight).
  int min_rows = 12;
  // The fit's RMS distance from the row centres, as a share of the band's
  // half width, above which the curve is refused (not one row).
  double max_rms_fraction = 0.6;
  // A row's pixels gather about its centre: their mean spread (standard
  // deviation of x in each image row), as a share of the band's half width,
  // above which the band holds no row (scattered vegetation: 0.58). In (0, 1].
  double max_spread_fraction = 0.45;
  int step_px = 4;  // row step of the polyline

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

struct RowCurve {
  double a = 0, b = 0, c = 0;  // x = a + b y + c y^2, image pixels
  double top = 0, bottom = 0;  // the rows it covers
  std::vector<Point> points;   // along the curve, top to bottom, every step_px rows
  double XAt(double y) const { return a + b * y + c * y * y; }
};

// The curve of the row around `line` on a vegetation mask (CV_8UC1, non-zero
// = vegetation, the frame's size), or nothing when the row's pixels do not
// support one.
std::optional<RowCurve> FitRowCurve(const Line& line, const cv::Mat& vegetation, const RowCurveOptions& options);

// A lane whose two boundaries have curves: the centerline is the midpoint
// of the curves on each row of the bottom third (where both cover it), and
// the steering follows it (SteeringFromCenterline). Returns false, leaving
// the estimate as it was, where the curves do not cover the bottom third.
bool FollowCurves(const RowCurve& left, const RowCurve& right, ImageSize size, const LaneOptions& options,
                  LaneEstimate& estimate);

}  // namespace agronav

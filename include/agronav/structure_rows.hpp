// Rows made by the soil's structure, not by green: bare ridges and furrows,
// wheel tracks, beds. Lit crests are brighter than the furrows beside them,
// so a pixel is marked where it is brighter than the ground across the rows
// around it, over a width that grows with the distance below the horizon
// (the rows' spacing in the image does too). Rows on the ground are parallel,
// so their images meet at one point on the horizon: the point whose rays
// (from it to the image's bottom) see the most contrast between marked and
// unmarked ground is the vanishing point, and the rays along which the mask
// is densest, each denser than the rays around it, are the rows. Needs the
// horizon: in a view looking down there is no depth to scale by, and no
// point on the horizon. No torch here.
//
//   if (auto horizon = EstimateHorizon(labels, {}))
//     lines = DetectStructureRows(bgr, *horizon, {});
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

#include "agronav/geometry.hpp"

namespace agronav {

// The name these rows go by: a frame's line source in its record, and the
// tracker's width kind of the lanes between them.
inline constexpr const char* kStructureLineSource = "structure";

struct StructureRowOptions {
  // Where the horizon is in view and the ground is bare, rows are looked
  // for in the structure before the method's own lines (pipeline.hpp).
  bool enabled = true;
  // ... and where the ground is bare: above this share of vegetation below
  // the horizon the rows are green ones (the network's and the vegetation
  // mask's), whose soil strips between would be read as rows. In [0, 1].
  double max_vegetation_share = 0.1;
  // At most this share (bare ground), the structure is read before the
  // method's own lines, which are then only a fallback: there the green
  // lines are a few plants', and a network's were learnt on green rows
  // (0.03: on the bare-ridge video no stop; above it, sparse green rows
  // seen from a cab are read worse than the network reads them). In
  // [0, max_vegetation_share].
  double max_vegetation_share_first = 0.03;
  // The width across which a pixel is compared, at the image's bottom, as a
  // share of the image width; it falls linearly to nothing at the horizon.
  double window_fraction = 0.08;
  // A pixel is marked where it is brighter than its window's mean by this
  // share of the window's standard deviation, in [0, 3].
  double min_contrast = 0.35;
  // Rows closer to the horizon than this share of the ground's height are
  // too crowded to see: left unmarked. In [0, 1).
  double skip_fraction = 0.08;
  // The vanishing point lines the rows up this many times better than the
  // median point along the horizon, or there is no structure (soil grain,
  // a clod's shadow lines up with some point too). In [1, 100].
  double min_alignment_gain = 3.0;
  // A row's ray is denser in marked pixels than the mean of the rays
  // within half a spacing of it by at least this, in [0, 1).
  double row_contrast = 0.06;
  // At most this many rows, strongest first (ridges come many to a view) ...
  int max_rows = 16;
  // ... and none unless this many: a structure is a repeated one.
  int min_rows = 4;
  // Rows are at least this far apart at the image's bottom, as a share of
  // its width, in (0, 0.5].
  double min_separation_fraction = 0.03;
  // The mask is smoothed this much more along the rows (vertically) than
  // across them: clods and stones are round, rows are long. In [1, 10].
  double along_smoothing = 3.0;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

// 255 where the BGR frame's ground is brighter than across the rows around
// it, 0 elsewhere (and everywhere above the horizon); the frame's size.
cv::Mat StructureMask(const cv::Mat& bgr, const Line& horizon, const StructureRowOptions& options);

// The share of the ground (the labels' pixels below the horizon) that is
// vegetation (adaptation classes); 0 where no ground is in view.
double VegetationShareBelow(const cv::Mat& labels, const Line& horizon);

// The rows of the ground's structure as lines from border to border,
// strongest first, scored by their contrast; none where no point on the
// horizon makes the marked pixels line up.
std::vector<ScoredLine> DetectStructureRows(const cv::Mat& bgr, const Line& horizon, const StructureRowOptions& options);

}  // namespace agronav

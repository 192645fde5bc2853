// The classical baseline: excess-green vegetation segmentation and crop-row
// lines found by voting over the vegetation mask. It needs no training and
// is the bar every learned model must clear.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"

namespace agronav {

struct ExcessGreenOptions {
  // Vegetation needs ExG = 2G - R - B (8-bit values, negatives clipped)
  // above both the image's Otsu threshold and this floor, so that a frame
  // of bare soil (ExG mostly below 15) is not split in two.
  int min_exg = 20;
  // Label bright, bluish or grey regions connected to the top border as sky.
  bool detect_sky = true;

  void Validate() const;
};

// Class mask in the adaptation set (soil, vegetation, sky), CV_8UC1, same
// size as the BGR input.
cv::Mat SegmentExcessGreen(const cv::Mat& bgr, const ExcessGreenOptions& options);

struct RowDetectorOptions {
  // Rows are searched between this share of the height and the bottom, where
  // perspective keeps them apart.
  double roi_top_fraction = 0.4;
  // The mask is reduced to this width before voting (speed; rows are wide).
  int working_width = 320;
  // Horizontal smoothing of the vegetation mask, as a share of the width.
  double smoothing_fraction = 0.012;
  // A row line must beat its rows' mean vegetation density by this much.
  double min_contrast = 0.12;
  // Distinct rows are at least this far apart on average over the ROI, as a
  // share of the width.
  double min_separation_fraction = 0.045;
  // Rows tilted more than this from the vertical are not searched.
  double max_tilt_deg = 70.0;
  // At most this many rows are returned, strongest first.
  int max_rows = 12;

  void Validate() const;
};

// Crop-row centre lines of a vegetation mask (non-zero = vegetation), as
// border-to-border lines in the mask's pixels; the score is the contrast.
std::vector<ScoredLine> DetectCropRows(const cv::Mat& vegetation, const RowDetectorOptions& options);

}  // namespace agronav

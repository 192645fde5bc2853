// The Deep Hough Transform's parameter space outside the network: training
// targets from ground-truth lines, and lines from a predicted probability
// map (algorithms.md, sections 3 and 4). No torch here.
//
//   HoughGrid grid;                                           // 400x400 image, 100x100 bins
//   cv::Mat target = HoughLabelMap(LinesToGridImage(lines, image_size, grid), grid);
//   auto lines = LinesFromHoughMap(probability, grid, {0.1, 0}, image_size);
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"

namespace agronav {

// Ground-truth lines of an image of `size` in the grid's image frame, as the
// reference prepares them: endpoints clamped to the image, scaled, rounded
// half to even. Degenerate results (both ends equal) are dropped.
std::vector<Line> LinesToGridImage(const std::vector<Line>& lines, ImageSize size, const HoughGrid& grid);

// The training target (CV_32F, numangle x numrho): +1 at each line's bin,
// the 5x5 binomial blur ([1 4 6 4 1] / 16, reflect-101 border), divided by
// its maximum (when positive). Lines are in the grid's image frame.
cv::Mat HoughLabelMap(const std::vector<Line>& grid_lines, const HoughGrid& grid);

// The horizontal mirror of a line in an image `width` pixels wide
// (x -> width - 1 - x), for flip augmentation.
Line FlipHorizontally(const Line& line, int width);

struct HoughPeak {
  double theta = 0;  // unweighted centroid of the component, in bins
  double rho = 0;
  double score = 0;  // the component's highest probability
  int pixels = 0;
};

// 4-connected components of probability > threshold (strict), in the raster
// order of each component's first pixel, as the reference labels them.
std::vector<HoughPeak> HoughPeaks(const cv::Mat& probability, double threshold);

struct HoughDecodeOptions {
  double threshold = 0.1;  // Agronav's (the DHT paper used 0.01)
  int max_lines = 0;       // keep the best-scoring components; 0 = all (the reference)
};

// Peaks -> border-to-border lines in the grid's image frame, then rescaled
// to `output` (section 1.7; the grid's own size keeps them). Peaks whose
// line misses the image are dropped. An empty result is valid.
std::vector<ScoredLine> LinesFromHoughMap(const cv::Mat& probability, const HoughGrid& grid,
                                          const HoughDecodeOptions& options, ImageSize output);

}  // namespace agronav

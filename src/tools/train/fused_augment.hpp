// Internal: the fused trainer's samples and their augmentation. Geometry
// first (a random crop of random scale and aspect, the resize to the
// network's input, a horizontal flip), the lines following it exactly; then
// the degradations of cameras the project never saw (low resolution, blur,
// JPEG) and the photometric distortion.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"
#include "agronav/tools/fused_training.hpp"
#include "core/random.hpp"

namespace agronav {

// A source sample as kept in memory: what it supervises and nothing else.
struct FusedSample {
  cv::Mat image;   // BGR
  cv::Mat labels;  // adaptation classes at the image's size; empty: no class supervision
  std::vector<bool> has_lines;           // per kind (FusedLineKindNames())
  std::vector<std::vector<Line>> lines;  // per kind, in the image's pixels
  // Per kind (or empty): lines neither true nor false, whose Hough bins add
  // nothing to the loss (the rows a pseudo-label's lattice places unseen).
  std::vector<std::vector<Line>> unsure;
};

// A batch item: the RGB input at the network's size, its labels (all ignore
// without class supervision) and each kind's lines in the input frame.
struct AugmentedSample {
  cv::Mat rgb, labels;
  std::vector<std::vector<Line>> lines;
  std::vector<std::vector<Line>> unsure;  // as the sample's: per kind, or empty
};

AugmentedSample Augment(const FusedSample& sample, const FusedTrainConfig& config, Random& random);

}  // namespace agronav

// Internal: the reference's training augmentation for segmentation, on
// OpenCV images: random rescale, random crop with a cap on one class's
// share, horizontal flip, photometric distortion, padding.
#pragma once

#include <opencv2/core.hpp>

#include "core/random.hpp"

namespace agronav {

struct AugmentOptions {
  int crop_height = 256, crop_width = 256;
  int base_short_side = 0;  // 0: keep the image's own scale
  double scale_min = 0.5, scale_max = 2.0;
  double cat_max_ratio = 0.75;
  bool flip = true;
  bool photometric = true;
};

// image: BGR, labels: class indices (255 ignore). Returns an RGB crop and its
// labels, both crop-sized (padding: image 0, labels 255).
void Augment(const cv::Mat& image_bgr, const cv::Mat& labels, const AugmentOptions& options, Random& random,
             cv::Mat& rgb_out, cv::Mat& labels_out);

// mmsegmentation's PhotoMetricDistortion on an RGB image: brightness +-32,
// contrast 0.5-1.5, saturation 0.5-1.5, hue +-18, each with probability 1/2,
// contrast before or after the colour changes at random.
void PhotometricDistortion(cv::Mat& rgb, Random& random);

}  // namespace agronav

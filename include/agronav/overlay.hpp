// The Agronav overlay: the frame and its colour mask blended with equal
// weight, the input of the line detector (algorithms.md, section 6).
#pragma once

#include <opencv2/core.hpp>

#include "agronav/classes.hpp"

namespace agronav {

// out = trunc(0.5 * frame + 0.5 * colour), per channel; both BGR CV_8UC3 of one size.
cv::Mat Overlay(const cv::Mat& frame_bgr, const cv::Mat& colour_mask_bgr);

// Overlay of a class-index mask, coloured with the palette of `set`.
cv::Mat OverlayLabels(const cv::Mat& frame_bgr, const cv::Mat& labels, ClassSet set);

}  // namespace agronav

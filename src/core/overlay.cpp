#include "agronav/overlay.hpp"

#include <opencv2/core.hpp>

#include "agronav/error.hpp"

namespace agronav {

cv::Mat Overlay(const cv::Mat& frame_bgr, const cv::Mat& colour_mask_bgr) {
  if (frame_bgr.type() != CV_8UC3 || colour_mask_bgr.type() != CV_8UC3 ||
      frame_bgr.size() != colour_mask_bgr.size())
    throw InputError("overlay needs two 8-bit BGR images of one size");
  // 0.5a + 0.5b is exact in float, so truncation equals (a + b) >> 1.
  cv::Mat out(frame_bgr.size(), CV_8UC3);
  for (int y = 0; y < frame_bgr.rows; ++y) {
    const auto* a = frame_bgr.ptr<std::uint8_t>(y);
    const auto* b = colour_mask_bgr.ptr<std::uint8_t>(y);
    auto* o = out.ptr<std::uint8_t>(y);
    for (int i = 0; i < frame_bgr.cols * 3; ++i) o[i] = static_cast<std::uint8_t>((a[i] + b[i]) >> 1);
  }
  return out;
}

cv::Mat OverlayLabels(const cv::Mat& frame_bgr, const cv::Mat& labels, ClassSet set) {
  return Overlay(frame_bgr, ColorizeMask(labels, set));
}

}  // namespace agronav

#include <algorithm>
#include <cassert>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/classical.hpp"
#include "agronav/error.hpp"

namespace agronav {
namespace {

// ExG = 2G - R - B on 8-bit values, negatives clipped to 0 (as Ahmadi et al.).
cv::Mat ExcessGreen8(const cv::Mat& bgr) {
  cv::Mat out(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    auto* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) o[x] = cv::saturate_cast<std::uint8_t>(2 * p[x][1] - p[x][2] - p[x][0]);
  }
  return out;
}

// Sky: in each column, the unbroken run of bright blue or grey pixels that
// starts at the top border; kept only if, taken together, it is smooth (soil
// and foliage are textured) and not a sliver.
cv::Mat SkyMask(const cv::Mat& bgr, const cv::Mat& vegetation) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::Mat blue, grey;
  cv::inRange(hsv, cv::Scalar(90, 40, 120), cv::Scalar(130, 255, 255), blue);
  cv::inRange(hsv, cv::Scalar(0, 0, 190), cv::Scalar(180, 25, 255), grey);
  const cv::Mat candidates = (blue | grey) & ~vegetation;

  cv::Mat gray, gx, gy, texture;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(gray, gray, cv::Size(5, 5), 0);
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, texture);

  cv::Mat sky(bgr.size(), CV_8UC1, cv::Scalar(0));
  double area = 0, texture_sum = 0;
  for (int x = 0; x < bgr.cols; ++x) {
    for (int y = 0; y < bgr.rows && candidates.at<std::uint8_t>(y, x); ++y) {
      sky.at<std::uint8_t>(y, x) = 255;
      texture_sum += texture.at<float>(y, x);
      ++area;
    }
  }
  // Thresholds: a Sobel magnitude of 40 on a blurred image separates clear
  // or overcast sky from soil; 1% of the frame rules out specks.
  if (area < 0.01 * bgr.total() || texture_sum / area > 40.0) sky.setTo(0);
  return sky;
}

}  // namespace

void ExcessGreenOptions::Validate() const {
  if (min_exg < 0 || min_exg > 254)
    throw ConfigError("excess_green.min_exg = " + std::to_string(min_exg) + ": must be in [0, 254]");
}

cv::Mat SegmentExcessGreen(const cv::Mat& bgr, const ExcessGreenOptions& options) {
  assert(bgr.type() == CV_8UC3);
  const cv::Mat exg = ExcessGreen8(bgr);
  cv::Mat unused;
  const double otsu = cv::threshold(exg, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const cv::Mat vegetation = exg > std::max(otsu, static_cast<double>(options.min_exg));

  cv::Mat labels(bgr.size(), CV_8UC1, cv::Scalar(adaptation::kSoil));
  labels.setTo(adaptation::kVegetation, vegetation);
  if (options.detect_sky) labels.setTo(adaptation::kSky, SkyMask(bgr, vegetation));
  return labels;
}

}  // namespace agronav

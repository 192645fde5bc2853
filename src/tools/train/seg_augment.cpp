#include "tools/train/seg_augment.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace agronav {
namespace {

void Brightness(cv::Mat& rgb, Random& r) {
  if (r.Chance(0.5)) rgb.convertTo(rgb, CV_8UC3, 1.0, r.Uniform(-32, 32));
}
void Contrast(cv::Mat& rgb, Random& r) {
  if (r.Chance(0.5)) rgb.convertTo(rgb, CV_8UC3, r.Uniform(0.5, 1.5), 0);
}

// The most frequent labelled class's share of the crop, and whether it holds
// more than one class.
bool Balanced(const cv::Mat& labels, double cat_max_ratio) {
  int counts[256] = {0};
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) ++counts[l[x]];
  }
  counts[255] = 0;
  int classes = 0, total = 0, most = 0;
  for (int c = 0; c < 255; ++c) {
    if (!counts[c]) continue;
    ++classes;
    total += counts[c];
    most = std::max(most, counts[c]);
  }
  return classes > 1 && most < cat_max_ratio * total;
}

}  // namespace

void PhotometricDistortion(cv::Mat& rgb, Random& r) {
  Brightness(rgb, r);
  const bool contrast_first = r.Chance(0.5);
  if (contrast_first) Contrast(rgb, r);
  const bool saturate = r.Chance(0.5), shift_hue = r.Chance(0.5);
  const double saturation = r.Uniform(0.5, 1.5);
  const int hue = static_cast<int>(std::lround(r.Uniform(-18, 18)));
  if (saturate || shift_hue) {
    cv::Mat hsv;
    cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);  // OpenCV hue is 0..179
    for (int y = 0; y < hsv.rows; ++y) {
      auto* p = hsv.ptr<cv::Vec3b>(y);
      for (int x = 0; x < hsv.cols; ++x) {
        if (saturate) p[x][1] = cv::saturate_cast<std::uint8_t>(p[x][1] * saturation);
        if (shift_hue) p[x][0] = static_cast<std::uint8_t>((p[x][0] + hue + 180) % 180);
      }
    }
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  }
  if (!contrast_first) Contrast(rgb, r);
}

void Augment(const cv::Mat& image_bgr, const cv::Mat& labels, const AugmentOptions& o, Random& r, cv::Mat& rgb_out,
             cv::Mat& labels_out) {
  double scale = o.base_short_side > 0 ? static_cast<double>(o.base_short_side) / std::min(image_bgr.cols, image_bgr.rows)
                                       : 1.0;
  scale *= r.Uniform(o.scale_min, o.scale_max);
  const cv::Size size(std::max(1, static_cast<int>(std::lround(image_bgr.cols * scale))),
                      std::max(1, static_cast<int>(std::lround(image_bgr.rows * scale))));
  cv::Mat image, label;
  cv::resize(image_bgr, image, size, 0, 0, cv::INTER_LINEAR);
  cv::resize(labels, label, size, 0, 0, cv::INTER_NEAREST);

  // Random crop; redrawn (up to 10 times) while one class dominates.
  const int ch = std::min(o.crop_height, size.height), cw = std::min(o.crop_width, size.width);
  cv::Rect crop;
  for (int attempt = 0; attempt < 10; ++attempt) {
    crop = cv::Rect(r.Int(0, size.width - cw), r.Int(0, size.height - ch), cw, ch);
    if (o.cat_max_ratio >= 1 || Balanced(label(crop), o.cat_max_ratio)) break;
  }
  cv::Mat rgb;
  cv::cvtColor(image(crop), rgb, cv::COLOR_BGR2RGB);
  cv::Mat lab = label(crop).clone();
  if (o.flip && r.Chance(0.5)) {
    cv::flip(rgb, rgb, 1);
    cv::flip(lab, lab, 1);
  }
  if (o.photometric) PhotometricDistortion(rgb, r);
  rgb_out = cv::Mat(o.crop_height, o.crop_width, CV_8UC3, cv::Scalar(0, 0, 0));
  labels_out = cv::Mat(o.crop_height, o.crop_width, CV_8UC1, cv::Scalar(255));
  rgb.copyTo(rgb_out(cv::Rect(0, 0, cw, ch)));
  lab.copyTo(labels_out(cv::Rect(0, 0, cw, ch)));
}

}  // namespace agronav

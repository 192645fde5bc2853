#include "tools/sim/cross_track_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/image_io.hpp"

namespace agronav {

void WriteCrossTrackPlot(const std::vector<double>& distance_m, const std::vector<double>& error_m, double limit_m,
                         const std::string& png) {
  const int width = 1000, height = 360, left = 70, right = 20, top = 30, bottom = 45;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double x_max = std::max(1.0, distance_m.empty() ? 1.0 : *std::max_element(distance_m.begin(), distance_m.end()));
  double y_max = 1.2 * limit_m * 100;
  for (double e : error_m) y_max = std::max(y_max, 1.1 * std::abs(e) * 100);
  auto to_pixel = [&](double x, double y_cm) {
    return cv::Point(static_cast<int>(left + (width - left - right) * x / x_max),
                     static_cast<int>(top + (height - top - bottom) * (0.5 - 0.5 * y_cm / y_max)));
  };
  const cv::Scalar grey(170, 170, 170), black(0, 0, 0), red(0, 0, 200), blue(180, 90, 20);
  cv::line(canvas, to_pixel(0, 0), to_pixel(x_max, 0), grey, 1);
  for (double sign : {-1.0, 1.0})
    for (double x = 0; x < x_max; x += x_max / 60)
      cv::line(canvas, to_pixel(x, sign * limit_m * 100), to_pixel(std::min(x_max, x + x_max / 120), sign * limit_m * 100),
               red, 1);
  cv::rectangle(canvas, to_pixel(0, y_max), to_pixel(x_max, -y_max), black, 1);
  std::vector<cv::Point> curve;
  for (size_t i = 0; i < distance_m.size(); ++i) curve.push_back(to_pixel(distance_m[i], error_m[i] * 100));
  if (curve.size() > 1) cv::polylines(canvas, curve, false, blue, 1, cv::LINE_AA);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(canvas, "cross-track error (cm) over the distance along the rows (m); dashed: the lane's free soil", {left, 20},
              font, 0.5, black, 1, cv::LINE_AA);
  for (double y : {-y_max, 0.0, y_max})
    cv::putText(canvas, fmt::format("{:+.1f}", y), to_pixel(0, y) + cv::Point(-62, 5), font, 0.45, black, 1, cv::LINE_AA);
  for (int k = 0; k <= 5; ++k)
    cv::putText(canvas, fmt::format("{:.0f}", x_max * k / 5), to_pixel(x_max * k / 5, -y_max) + cv::Point(-10, 20), font,
                0.45, black, 1, cv::LINE_AA);
  WriteImageAtomic(png, canvas);
}

}  // namespace agronav

#include "tools/train/fused_augment.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/hough_space.hpp"
#include "models/lines/line_model_file.hpp"
#include "tools/train/seg_augment.hpp"

namespace agronav {

AugmentedSample Augment(const FusedSample& s, const FusedTrainConfig& c, Random& random) {
  const ImageSize input = c.input;
  cv::Rect crop(0, 0, s.image.cols, s.image.rows);
  if (random.Chance(c.crop_probability)) {
    const double scale = random.Uniform(c.crop_min_scale, 1.0);
    const double aspect = std::exp(random.Uniform(std::log(0.8), std::log(1.25)));
    crop.width = std::clamp(int(std::lround(s.image.cols * scale * std::sqrt(aspect))), 16, s.image.cols);
    crop.height = std::clamp(int(std::lround(s.image.rows * scale / std::sqrt(aspect))), 16, s.image.rows);
    crop.x = random.Int(0, s.image.cols - crop.width);
    crop.y = random.Int(0, s.image.rows - crop.height);
  }
  const bool flip = c.flip && random.Chance(0.5);
  AugmentedSample a;
  cv::Mat bgr = ResizeForLines(s.image(crop), input).clone();  // changed in place below: never the stored sample
  if (s.labels.empty()) {
    a.labels = cv::Mat(input.height, input.width, CV_8UC1, cv::Scalar(kIgnoreLabel));
  } else {
    cv::resize(s.labels(crop), a.labels, cv::Size(input.width, input.height), 0, 0, cv::INTER_NEAREST);
  }
  if (flip) {
    cv::flip(bgr, bgr, 1);
    cv::flip(a.labels, a.labels, 1);
  }
  const ImageSize crop_size{crop.width, crop.height};
  // The lines of the sample into the input frame: cropped, scaled, flipped.
  auto follow = [&](const std::vector<std::vector<Line>>& from) {
    std::vector<std::vector<Line>> to(from.size());
    for (size_t k = 0; k < from.size(); ++k)
      for (const Line& l : from[k]) {
        const Line shifted{{l.p1.x - crop.x, l.p1.y - crop.y}, {l.p2.x - crop.x, l.p2.y - crop.y}};
        const std::optional<Line> inside = ClipToImage(shifted, crop_size);
        if (!inside) continue;
        const Line scaled = ScaleLine(*inside, crop_size, input);
        to[k].push_back(flip ? FlipHorizontally(scaled, input.width) : scaled);
      }
    return to;
  };
  a.lines = follow(s.lines);
  a.unsure = follow(s.unsure);
  if (random.Chance(c.low_resolution_probability)) {
    const double f = random.Uniform(0.35, 0.75);
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(std::max(8, int(input.width * f)), std::max(8, int(input.height * f))), 0, 0,
               cv::INTER_AREA);
    cv::resize(small, bgr, cv::Size(input.width, input.height), 0, 0, cv::INTER_LINEAR);
  }
  if (random.Chance(c.blur_probability)) cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), random.Uniform(0.5, 1.6));
  if (random.Chance(c.jpeg_probability)) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, random.Int(30, 90)});
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  cv::cvtColor(bgr, a.rgb, cv::COLOR_BGR2RGB);
  if (c.photometric) PhotometricDistortion(a.rgb, random);
  return a;
}


}  // namespace agronav

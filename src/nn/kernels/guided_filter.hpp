// Internal: the guided filter with a colour guide (He, Sun and Tang,
// "Guided Image Filtering", TPAMI 2013, section 3.5). A network's class
// scores come at a coarse stride and are resized smoothly, so the mask's
// edges fall between the image's; filtered with the frame as guide, each
// score becomes a local linear function of the pixel's colour (fitted to
// the scores over each window), and its edges follow the image's
// (FusedModelOptions::mask_refinement).
#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// guide: CV_8UC3 (any channel order); its window statistics are computed
// once (on libtorch's threads), for every map filtered with it. Windows of
// (2 radius + 1)^2 pixels; eps is added to the colour covariance (colours in
// [0, 1]): larger, smoother. Throws InputError (a bad guide) or ConfigError
// (radius < 1, eps <= 0). Its planes live in the constructing thread's
// buffers, kept for the next frame: one GuidedFilter at a time on a thread
// (a second throws std::logic_error).
class GuidedFilter {
 public:
  GuidedFilter(const cv::Mat& guide, int radius, double eps, KernelRoute route = FastestRoute());
  ~GuidedFilter();
  GuidedFilter(const GuidedFilter&) = delete;
  GuidedFilter& operator=(const GuidedFilter&) = delete;

  // map: CV_32FC1 of the guide's size, filtered in place: q = mean(a) . I +
  // mean(b), with a, b the regularised least-squares fit of the map on the
  // colour over each window. Outside the image the border pixels repeat.
  // Const: several maps may be filtered on several threads at once.
  void Apply(cv::Mat& map) const;

 private:
  struct Guide;
  std::unique_ptr<Guide> guide_;
};

}  // namespace agronav::nn

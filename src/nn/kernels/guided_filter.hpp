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

  // map: CV_32FC1 of the guide's size. Its regularised least-squares fit on
  // the colour over each window, a and b, averaged over the windows that
  // hold each pixel: 4 planes of the guide's size written one after another
  // to `means` (rows x cols floats each), mean(a) for the guide's 3 channels
  // in their order, then mean(b). Outside the image the border pixels
  // repeat. The filtered map is q = mean(a) . I + mean(b) at the guide's
  // pixels (I its colour in [0, 1]); resized to a larger image of the same
  // view and evaluated with its colours, the fits give it at that image's
  // pixels (He and Sun's fast guided filter, arXiv 1505.00996), its edges the
  // larger image's. Const: several maps may be fitted on several threads at
  // once.
  void FitMeans(const cv::Mat& map, float* means) const;

 private:
  struct Guide;
  std::unique_ptr<Guide> guide_;
};

}  // namespace agronav::nn

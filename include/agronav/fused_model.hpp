// The fused navigation model: one network pass per frame gives both the
// segmentation (adaptation classes) and the Deep Hough maps of two line
// kinds, "row" (crop-row centre lines) and "boundary" (crop / traversable-
// ground boundaries). Trained by `agronav train fused`.
//
//   auto model = agronav::FusedModel::Load("models/nav-fused-mobilenetv3-small-os16-hough-context.agronav");
//   agronav::FusedAnalysis a = model->Analyse(frame_bgr);
//   auto rows = model->Lines(a, "row");   // in the frame's pixels, border to border
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/classes.hpp"
#include "agronav/geometry.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/precision.hpp"

namespace agronav {

struct FusedModelInfo {
  std::string path;
  std::string architecture = "fused-mobilenetv3-small";  // fused-mobilenetv3-small | -small-os16 | -large
  ClassSet classes = ClassSet::kAdaptation;
  int num_classes = 8;
  int numangle = 100;
  int numrho = 100;
  ImageSize input{320, 320};  // frames are resized to it (aspect not kept)
  // The kind whose lines bound the lane by default (the model card says why).
  std::string default_line_kind = "row";
  long long parameters = 0;

  HoughGrid grid() const { return {input, numangle, numrho}; }
};

// The class probabilities filtered with the frame as guide (a guided filter,
// He, Sun and Tang 2013, colour guide) before the labels are taken: each
// becomes a local linear function of the pixel's colour, fitted over each
// window of the network's input and evaluated with the frame's own colours
// (the fast guided filter), so that the mask's edges follow the frame's
// rather than the head's stride-2 map or the input's pixels.
struct MaskRefinement {
  int radius = 4;     // window (2 radius + 1)^2 pixels of the network's input (at most 64)
  double eps = 1e-4;  // added to the window's colour covariance (colours in [0, 1]): larger, smoother
  // The filtered vegetation score's weight against the other classes' in
  // each pixel's choice (> 0; 1: none). The window fits pull thin leaves
  // towards the soil around them; the shipped model's value and how it was
  // chosen are in its card.
  double vegetation_weight = 1.1;
};

struct FusedModelOptions {
  HoughDecodeOptions decode;
  Precision precision = Precision::kFloat32;  // bf16: see precision.hpp
  // nullopt: the labels of the resized class scores as they are.
  std::optional<MaskRefinement> mask_refinement = MaskRefinement{};
};

// One frame's network outputs.
struct FusedAnalysis {
  ImageSize frame;
  cv::Mat labels;  // class indices (of info().classes) at the frame's size, CV_8UC1
  // Sigmoid maps over (theta, rho) bins, CV_32F numangle x numrho, one per
  // kind in the order of FusedLineKindNames().
  std::vector<cv::Mat> hough;
};

// "row", "boundary": the fused network's line kinds, in its channel order
// (agronav_models).
const std::vector<std::string>& FusedLineKindNames();

// Thread-safe: calls from several threads are allowed; their network passes
// run one at a time (the convolutions keep per-call state), the rest in
// parallel. For frames in parallel, load one model per thread.
//
// Load lives in agronav (no torch); the networks in agronav_models, which
// Load brings into the process on first use (learned_models.hpp).
class FusedModel {
 public:
  // Throws InputError for a missing, corrupt, truncated or foreign file.
  static std::unique_ptr<FusedModel> Load(const std::string& path, const FusedModelOptions& options = {});
  virtual ~FusedModel();

  // frame: 8-bit BGR of any size.
  virtual FusedAnalysis Analyse(const cv::Mat& frame_bgr) const = 0;
  // The decoded lines of one kind, in the frame's pixels (throws ConfigError
  // for a kind the model does not have).
  virtual std::vector<ScoredLine> Lines(const FusedAnalysis& analysis, const std::string& kind) const = 0;
  // The same at another probability threshold than the options' (a second,
  // more permissive look at the maps of one pass).
  virtual std::vector<ScoredLine> Lines(const FusedAnalysis& analysis, const std::string& kind,
                                        double threshold) const = 0;
  virtual const FusedModelInfo& info() const = 0;

 protected:
  FusedModel() = default;
};

}  // namespace agronav

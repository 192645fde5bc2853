// Learned semantic line detection: a trained Deep Hough Transform network
// read from its model file (backbone, bins, input size and line kind are
// recorded in it), and the reference's decoding of its output.
//
//   auto detector = agronav::LearnedLineDetector::Load("models/lines.agronav");
//   std::vector<agronav::ScoredLine> lines = detector->Detect(overlay_bgr);   // may be empty
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/precision.hpp"

namespace agronav {

struct LineModelInfo {
  std::string path;
  std::string backbone;  // mobilenetv2, resnet18, resnet50
  int numangle = 100;
  int numrho = 100;
  ImageSize input{400, 400};        // the network's input size (images are resized to it)
  std::string line_kind = "boundary";  // boundary (crop / soil), row (crop-row centres) or semantic
  std::string input_kind = "overlay";  // what it was trained on: raw frames or overlays
  long long parameters = 0;

  HoughGrid grid() const { return {input, numangle, numrho}; }
};

struct LineDetectorOptions {
  HoughDecodeOptions decode;
  bool fold_batchnorm = true;  // inference speed-ups
  bool channels_last = true;
  Precision precision = Precision::kFloat32;  // bf16: see precision.hpp
};

// Thread-safe: calls from several threads are allowed; their network passes
// run one at a time. For frames in parallel, load one detector per thread.
//
// Load lives in agronav (no torch); the networks in agronav_models, which
// Load brings into the process on first use (learned_models.hpp).
class LearnedLineDetector {
 public:
  // Throws InputError for a missing, corrupt, truncated or foreign file.
  static std::unique_ptr<LearnedLineDetector> Load(const std::string& path, const LineDetectorOptions& options = {});
  virtual ~LearnedLineDetector();

  // Lines of an 8-bit BGR input of any size (the kind info().input_kind
  // names), in its pixels, border to border. Empty when none is found.
  virtual std::vector<ScoredLine> Detect(const cv::Mat& input_bgr) const = 0;
  // The sigmoid map over (theta, rho) bins, CV_32F numangle x numrho.
  virtual cv::Mat Probability(const cv::Mat& input_bgr) const = 0;
  virtual const LineModelInfo& info() const = 0;

 protected:
  LearnedLineDetector() = default;
};

// Every backbone that `agronav train lines` can build (agronav_models).
std::string KnownLineBackbones();

}  // namespace agronav

// Learned semantic segmentation at inference: a trained network read from
// its model file (architecture and class set are recorded in it).
//
//   auto segmenter = agronav::LearnedSegmenter::Load("models/seg.agronav");
//   cv::Mat labels = segmenter->Segment(frame_bgr);   // class indices, frame size
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/classes.hpp"
#include "agronav/precision.hpp"

namespace agronav {

struct SegModelInfo {
  std::string path;
  std::string architecture;  // e.g. "mobilenetv3-large-lraspp"
  ClassSet classes = ClassSet::kAdaptation;
  int num_classes = 0;
  long long parameters = 0;
  int int8_layers = 0;  // layers with an int8 calibration (QuantizeSegModel)
};

struct SegmenterOptions {
  // Frames are resized so that the network sees this width (aspect kept,
  // rounded to a multiple of 8); 0 keeps the frame's size.
  int input_width = 640;
  // Inference speed-ups: BatchNorm folded into convolutions, NHWC layout.
  bool fold_batchnorm = true;
  bool channels_last = true;
  Precision precision = Precision::kFloat32;  // bf16, int8: see precision.hpp
};

// Thread-safe: calls from several threads are allowed; their network passes
// run one at a time. For frames in parallel, load one segmenter per thread.
// Load lives in agronav (no torch); the networks in agronav_models, which
// Load brings into the process on first use (learned_models.hpp).
class LearnedSegmenter {
 public:
  // Throws InputError for a missing, corrupt, truncated or foreign file.
  static std::unique_ptr<LearnedSegmenter> Load(const std::string& path, const SegmenterOptions& options = {});
  virtual ~LearnedSegmenter();

  // Class indices (of info().classes) at the frame's size; frame: 8-bit BGR.
  virtual cv::Mat Segment(const cv::Mat& frame_bgr) const = 0;
  // The same, and the softmax maximum of each pixel (CV_32F, 0..1).
  virtual cv::Mat Segment(const cv::Mat& frame_bgr, cv::Mat& confidence) const = 0;
  virtual const SegModelInfo& info() const = 0;

 protected:
  LearnedSegmenter() = default;
};

// Calibrates a model for int8 inference (Precision::kInt8): runs it in float32
// over `frames` (8-bit BGR, like those it will see) at `input_width`, and
// records each int8-capable layer's input and output range (the mean over
// the frames of each frame's largest magnitude); writes the model with them
// to `out_path` (atomically). Only
// MobileNetV3 networks have int8 layers: others are an InputError.
// Returns the number of layers calibrated. In agronav_models (link
// agronav::models), as the tools are.
int QuantizeSegModel(const std::string& model_path, const std::vector<cv::Mat>& frames, int input_width,
                     const std::string& out_path);

// Every architecture that `agronav train seg` can build (agronav_models).
std::string KnownSegArchitectures();

}  // namespace agronav

#include <mutex>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/segmenter.hpp"
#include "models/learned_model_loaders.hpp"
#include "nn/layers.hpp"
#include "models/seg/model_file.hpp"

namespace agronav {

namespace {

// A segmentation network behind the LearnedSegmenter interface.
class SegNetworkSegmenter final : public LearnedSegmenter {
 public:
  SegNetworkSegmenter(SegModel model, const SegmenterOptions& options) : model_(std::move(model)), options_(options) {}

  cv::Mat Segment(const cv::Mat& frame_bgr) const override {
    const std::lock_guard<std::mutex> lock(forward_);
    return SegmentWith(*model_.network, frame_bgr, options_.input_width, options_.channels_last);
  }

  cv::Mat Segment(const cv::Mat& frame_bgr, cv::Mat& confidence) const override {
    const std::lock_guard<std::mutex> lock(forward_);
    return SegmentWith(*model_.network, frame_bgr, options_.input_width, options_.channels_last, &confidence);
  }

  const SegModelInfo& info() const override { return model_.info; }

 private:
  // The network keeps its convolutions' plans between passes (under forward_).
  mutable SegModel model_;
  SegmenterOptions options_;
  // One forward at a time: the network's convolutions keep their oneDNN
  // plans between calls (segmenter.hpp: concurrent calls wait).
  mutable std::mutex forward_;
};

}  // namespace

std::unique_ptr<LearnedSegmenter> LoadSegNetworkSegmenter(const std::string& path, const SegmenterOptions& options) {
  SegModel model = LoadSegModel(path);
  try {
    nn::PrepareForInference(*model.network, options.fold_batchnorm, options.channels_last, options.precision);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  return std::make_unique<SegNetworkSegmenter>(std::move(model), options);
}

int QuantizeSegModel(const std::string& model_path, const std::vector<cv::Mat>& frames, int input_width,
                     const std::string& out_path) {
  if (frames.empty()) throw InputError(model_path + ": int8 calibration needs at least one frame");
  SegModel model = LoadSegModel(model_path);
  // The folded float32 network sees what the int8 one will; its ranges go
  // onto the file's (unfolded) network, whose module paths are the same.
  SegModel folded = LoadSegModel(model_path);
  nn::PrepareForInference(*folded.network, true, true, Precision::kFloat32);
  {
    const nn::CalibrationRecorder recording;
    for (const cv::Mat& frame : frames) SegmentWith(*folded.network, frame, input_width, true);
  }
  const auto ranges = nn::Int8Ranges(*folded.network);
  if (ranges.empty())
    throw InputError(model_path + ": a " + model.info.architecture + " network has no int8 layers (MobileNetV3 networks have)");
  nn::SetInt8Ranges(*model.network, ranges);
  SaveSegModel(model, out_path);
  return static_cast<int>(ranges.size());
}

std::string KnownSegArchitectures() {
  return fmt::format("{}", fmt::join(nn::SegArchitectures(), ", "));
}

}  // namespace agronav

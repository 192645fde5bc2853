#include <mutex>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/segmenter.hpp"
#include "nn/layers.hpp"
#include "runtime/seg/model_file.hpp"

namespace agronav {

struct LearnedSegmenter::Impl {
  SegModel model;
  SegmenterOptions options;
  // One forward at a time: the network's convolutions keep their oneDNN
  // plans between calls (segmenter.hpp: concurrent calls wait).
  std::mutex forward;
};

LearnedSegmenter::LearnedSegmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LearnedSegmenter::~LearnedSegmenter() = default;

std::unique_ptr<LearnedSegmenter> LearnedSegmenter::Load(const std::string& path, const SegmenterOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->model = LoadSegModel(path);
  impl->options = options;
  try {
    nn::PrepareForInference(*impl->model.network, options.fold_batchnorm, options.channels_last, options.precision);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  return std::unique_ptr<LearnedSegmenter>(new LearnedSegmenter(std::move(impl)));
}

const SegModelInfo& LearnedSegmenter::info() const { return impl_->model.info; }

cv::Mat LearnedSegmenter::Segment(const cv::Mat& frame_bgr) const {
  const std::lock_guard<std::mutex> lock(impl_->forward);
  return SegmentWith(*impl_->model.network, frame_bgr, impl_->options.input_width, impl_->options.channels_last);
}

cv::Mat LearnedSegmenter::Segment(const cv::Mat& frame_bgr, cv::Mat& confidence) const {
  const std::lock_guard<std::mutex> lock(impl_->forward);
  return SegmentWith(*impl_->model.network, frame_bgr, impl_->options.input_width, impl_->options.channels_last,
                     &confidence);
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

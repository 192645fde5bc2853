#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/segmenter.hpp"
#include "model_file.hpp"
#include "nn/layers.hpp"

namespace agronav {

struct LearnedSegmenter::Impl {
  SegModel model;
  SegmenterOptions options;
};

LearnedSegmenter::LearnedSegmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LearnedSegmenter::~LearnedSegmenter() = default;

std::unique_ptr<LearnedSegmenter> LearnedSegmenter::Load(const std::string& path, const SegmenterOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->model = LoadSegModel(path);
  impl->options = options;
  nn::PrepareForInference(*impl->model.network, options.fold_batchnorm, options.channels_last, options.precision);
  return std::unique_ptr<LearnedSegmenter>(new LearnedSegmenter(std::move(impl)));
}

const SegModelInfo& LearnedSegmenter::info() const { return impl_->model.info; }

cv::Mat LearnedSegmenter::Segment(const cv::Mat& frame_bgr) const {
  return SegmentWith(*impl_->model.network, frame_bgr, impl_->options.input_width, impl_->options.channels_last);
}

cv::Mat LearnedSegmenter::Segment(const cv::Mat& frame_bgr, cv::Mat& confidence) const {
  return SegmentWith(*impl_->model.network, frame_bgr, impl_->options.input_width, impl_->options.channels_last,
                     &confidence);
}

std::string KnownSegArchitectures() {
  return fmt::format("{}", fmt::join(nn::SegArchitectures(), ", "));
}

}  // namespace agronav

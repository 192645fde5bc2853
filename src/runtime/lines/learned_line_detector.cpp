#include <mutex>

#include <fmt/format.h>

#include "agronav/line_detector.hpp"
#include "nn/layers.hpp"
#include "runtime/lines/line_model_file.hpp"

namespace agronav {

struct LearnedLineDetector::Impl {
  LineModel model;
  LineDetectorOptions options;
  // One forward at a time: the network's convolutions keep their oneDNN
  // plans between calls (line_detector.hpp: concurrent calls wait).
  std::mutex forward;
};

LearnedLineDetector::LearnedLineDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LearnedLineDetector::~LearnedLineDetector() = default;

std::unique_ptr<LearnedLineDetector> LearnedLineDetector::Load(const std::string& path,
                                                               const LineDetectorOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->model = LoadLineModel(path);
  impl->options = options;
  nn::PrepareForInference(*impl->model.network, options.fold_batchnorm, options.channels_last,
                          FloatPrecision(options.precision));
  return std::unique_ptr<LearnedLineDetector>(new LearnedLineDetector(std::move(impl)));
}

const LineModelInfo& LearnedLineDetector::info() const { return impl_->model.info; }

cv::Mat LearnedLineDetector::Probability(const cv::Mat& input_bgr) const {
  torch::InferenceMode inference;
  const cv::Mat resized = ResizeForLines(input_bgr, impl_->model.info.input);
  nn::LineNetworkImpl& network = *impl_->model.network;
  const torch::Tensor x = LineBatch({resized}, impl_->options.channels_last).to(nn::WeightType(network));
  const std::lock_guard<std::mutex> lock(impl_->forward);
  return ProbabilityMap(network.forward(x), 0);
}

std::vector<ScoredLine> LearnedLineDetector::Detect(const cv::Mat& input_bgr) const {
  return LinesFromHoughMap(Probability(input_bgr), impl_->model.info.grid(), impl_->options.decode,
                           {input_bgr.cols, input_bgr.rows});
}

std::string KnownLineBackbones() {
  return fmt::format("{}", fmt::join(nn::LineBackbones(), ", "));
}

}  // namespace agronav

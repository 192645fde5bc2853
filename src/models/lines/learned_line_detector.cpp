#include <mutex>

#include <fmt/format.h>

#include "agronav/line_detector.hpp"
#include "models/learned_model_loaders.hpp"
#include "nn/layers.hpp"
#include "models/lines/line_model_file.hpp"

namespace agronav {

namespace {

// A Deep Hough line network behind the LearnedLineDetector interface.
class LineNetworkDetector final : public LearnedLineDetector {
 public:
  LineNetworkDetector(LineModel model, const LineDetectorOptions& options)
      : model_(std::move(model)), options_(options) {}

  cv::Mat Probability(const cv::Mat& input_bgr) const override {
    torch::InferenceMode inference;
    const cv::Mat resized = ResizeForLines(input_bgr, model_.info.input);
    nn::LineNetworkImpl& network = *model_.network;
    const torch::Tensor x = LineBatch({resized}, options_.channels_last).to(nn::WeightType(network));
    const std::lock_guard<std::mutex> lock(forward_);
    return ProbabilityMap(network.forward(x), 0);
  }

  std::vector<ScoredLine> Detect(const cv::Mat& input_bgr) const override {
    return LinesFromHoughMap(Probability(input_bgr), model_.info.grid(), options_.decode,
                             {input_bgr.cols, input_bgr.rows});
  }

  const LineModelInfo& info() const override { return model_.info; }

 private:
  // The network keeps its convolutions' plans between passes (under forward_).
  mutable LineModel model_;
  LineDetectorOptions options_;
  // One forward at a time: the network's convolutions keep their oneDNN
  // plans between calls (line_detector.hpp: concurrent calls wait).
  mutable std::mutex forward_;
};

}  // namespace

std::unique_ptr<LearnedLineDetector> LoadLineNetworkDetector(const std::string& path,
                                                             const LineDetectorOptions& options) {
  LineModel model = LoadLineModel(path);
  nn::PrepareForInference(*model.network, options.fold_batchnorm, options.channels_last,
                          FloatPrecision(options.precision));
  return std::make_unique<LineNetworkDetector>(std::move(model), options);
}

std::string KnownLineBackbones() {
  return fmt::format("{}", fmt::join(nn::LineBackbones(), ", "));
}

}  // namespace agronav

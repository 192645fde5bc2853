#include "agronav/fused_model.hpp"

#include <mutex>

#include "agronav/error.hpp"

#include "nn/kernels/argmax_of_resized.hpp"
#include "nn/layers.hpp"
#include "runtime/fused/fused_model_file.hpp"
#include "runtime/lines/line_model_file.hpp"

namespace agronav {

struct FusedModel::Impl {
  FusedModelFile model;
  FusedModelOptions options;
  // The network's convolutions keep their oneDNN plans between calls: one
  // forward at a time (fused_model.hpp: concurrent calls wait).
  std::mutex forward;
};

FusedModel::FusedModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FusedModel::~FusedModel() = default;

std::unique_ptr<FusedModel> FusedModel::Load(const std::string& path, const FusedModelOptions& options) {
  if (options.precision == Precision::kInt8)
    throw ConfigError("precision int8: the fused model has no int8 calibration (agronav quantize calibrates "
                      "segmentation models); use fp32 or bf16");
  auto impl = std::make_unique<Impl>();
  impl->model = LoadFusedModel(path);
  impl->options = options;
  nn::PrepareForInference(*impl->model.network, /*fold_batchnorm=*/true, /*channels_last=*/true, options.precision);
  return std::unique_ptr<FusedModel>(new FusedModel(std::move(impl)));
}

const FusedModelInfo& FusedModel::info() const { return impl_->model.info; }

FusedAnalysis FusedModel::Analyse(const cv::Mat& frame_bgr) const {
  torch::InferenceMode inference;
  const FusedModelInfo& info = impl_->model.info;
  nn::FusedNetworkImpl& network = *impl_->model.network;
  const torch::Tensor x = LineBatch({ResizeForLines(frame_bgr, info.input)}, /*channels_last=*/true)
                              .to(nn::WeightType(network));
  nn::FusedOutputs out;
  {
    const std::lock_guard<std::mutex> lock(impl_->forward);
    out = network.forward(x);
  }
  FusedAnalysis analysis;
  analysis.frame = {frame_bgr.cols, frame_bgr.rows};
  const torch::Tensor labels =
      nn::ArgmaxOfResized(out.seg_logits, {{info.input.height, info.input.width}, {frame_bgr.rows, frame_bgr.cols}})[0]
          .contiguous();
  analysis.labels = cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_8UC1, labels.data_ptr<std::uint8_t>()).clone();
  const torch::Tensor probability = torch::sigmoid(out.hough_logits[0]).contiguous();
  for (int64_t k = 0; k < probability.size(0); ++k)
    analysis.hough.push_back(
        cv::Mat(info.numangle, info.numrho, CV_32F, probability[k].data_ptr<float>()).clone());
  return analysis;
}

std::vector<ScoredLine> FusedModel::Lines(const FusedAnalysis& analysis, const std::string& kind) const {
  return Lines(analysis, kind, impl_->options.decode.threshold);
}

std::vector<ScoredLine> FusedModel::Lines(const FusedAnalysis& analysis, const std::string& kind,
                                          double threshold) const {
  const int index = FusedLineKindIndex(kind);
  HoughDecodeOptions decode = impl_->options.decode;
  decode.threshold = threshold;
  return LinesFromHoughMap(analysis.hough.at(static_cast<size_t>(index)), impl_->model.info.grid(), decode,
                           analysis.frame);
}

}  // namespace agronav

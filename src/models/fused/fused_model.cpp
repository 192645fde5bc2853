#include "agronav/fused_model.hpp"

#include <array>
#include <cstdint>
#include <mutex>
#include <vector>

#include <ATen/Parallel.h>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"

#include "nn/kernels/argmax_of_resized.hpp"
#include "nn/kernels/guided_filter.hpp"
#include "nn/layers.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/learned_model_loaders.hpp"
#include "models/lines/line_model_file.hpp"

namespace agronav {
namespace {

// The classes whose probability ([1, K, h, w]) reaches half of 1 / K
// somewhere: the largest of K probabilities is at least 1 / K, so the others
// are never chosen without the filter either. A field frame has two or three
// of eight; the refinement's time goes with their number.
std::vector<std::uint8_t> PresentClasses(const torch::Tensor& probability) {
  const int64_t classes = probability.size(1);
  const torch::Tensor present =
      torch::nonzero(probability[0].amax({1, 2}) >= 0.5 / static_cast<double>(classes)).flatten().contiguous();
  std::vector<std::uint8_t> out;
  for (int64_t k = 0; k < present.size(0); ++k) out.push_back(static_cast<std::uint8_t>(present[k].item<int64_t>()));
  return out;
}

// [1, K, 1, 1]: each class's weight in the choice, the vegetation's (crop and
// weed in the Agroscapes set) `vegetation`, the others' 1.
torch::Tensor ClassWeights(const std::vector<std::uint8_t>& classes, ClassSet set, double vegetation) {
  const LabelMap agroscapes = AgroscapesToAdaptation();
  torch::Tensor weight = torch::ones({1, static_cast<int64_t>(classes.size()), 1, 1});
  for (size_t k = 0; k < classes.size(); ++k)
    if ((set == ClassSet::kAdaptation ? classes[k] : agroscapes[classes[k]]) == adaptation::kVegetation)
      weight[0][static_cast<int64_t>(k)] = vegetation;
  return weight;
}

// [1, 4 (K - 1), h, w]: the guided fits (GuidedFilter::FitMeans) of each
// score ([K, h, w], at the guide's size) less the first one's.
torch::Tensor FittedDifferences(const torch::Tensor& scores, const cv::Mat& guide_bgr, const MaskRefinement& refinement) {
  const int64_t count = scores.size(0);
  const torch::Tensor difference = (scores.slice(0, 1) - scores[0]).contiguous();
  const nn::GuidedFilter filter(guide_bgr, refinement.radius, refinement.eps);
  torch::Tensor models = torch::empty({1, 4 * (count - 1), guide_bgr.rows, guide_bgr.cols});
  at::parallel_for(0, count - 1, 1, [&](int64_t begin, int64_t end) {
    for (int64_t m = begin; m < end; ++m) {
      const cv::Mat map(guide_bgr.rows, guide_bgr.cols, CV_32F, difference[m].data_ptr<float>());
      filter.FitMeans(map, models[0][4 * m].data_ptr<float>());
    }
  });
  return models;
}

// uint8 [H, W] of the frame: the class of the largest score, from the
// network's input size. Refined: the present classes' probabilities,
// weighted, fitted on the input's colours as differences from the first
// one's (the guided filter is linear in its map, so the class of the largest
// filtered score is that of the largest filtered difference, or the first
// where none is above 0), the fits evaluated with the frame's colours.
torch::Tensor Labels(const torch::Tensor& seg_logits, ClassSet classes_of_model, const cv::Mat& input_bgr,
                     const cv::Mat& frame_bgr, const std::optional<MaskRefinement>& refinement) {
  const std::array<int64_t, 2> input{input_bgr.rows, input_bgr.cols}, frame{frame_bgr.rows, frame_bgr.cols};
  if (!refinement) return nn::ArgmaxOfResized(seg_logits, {input, frame})[0].contiguous();
  const torch::Tensor coarse = torch::softmax(seg_logits.to(torch::kFloat).contiguous(), 1);
  const std::vector<std::uint8_t> present = PresentClasses(coarse);
  if (present.size() == 1) return torch::full({frame[0], frame[1]}, present[0], torch::kUInt8);
  // The head's probabilities at its own stride (a quarter of the input's
  // pixels), those of the classes present, weighted, resized to the input.
  const torch::Tensor index = torch::tensor(std::vector<int64_t>(present.begin(), present.end()));
  const torch::Tensor scores = nn::Resize(coarse.index_select(1, index) *
                                              ClassWeights(present, classes_of_model, refinement->vegetation_weight),
                                          {input[0], input[1]})[0];
  const cv::Mat pixels = frame_bgr.isContinuous() ? frame_bgr : frame_bgr.clone();
  const torch::Tensor colour = torch::from_blob(pixels.data, {1, frame[0], frame[1], 3}, torch::kUInt8);
  torch::Tensor labels = nn::ArgmaxOfResizedLinearModels(FittedDifferences(scores, input_bgr, *refinement), colour,
                                                         {frame})[0].contiguous();
  std::uint8_t* label = labels.data_ptr<std::uint8_t>();
  for (int64_t i = 0; i < labels.numel(); ++i) label[i] = present[label[i]];
  return labels;
}

// The fused network behind the FusedModel interface.
class FusedNetworkModel final : public FusedModel {
 public:
  FusedNetworkModel(FusedModelFile model, const FusedModelOptions& options)
      : model_(std::move(model)), options_(options) {}

  FusedAnalysis Analyse(const cv::Mat& frame_bgr) const override {
    torch::InferenceMode inference;
    const FusedModelInfo& info = model_.info;
    nn::FusedNetworkImpl& network = *model_.network;
    const cv::Mat input_bgr = ResizeForLines(frame_bgr, info.input);
    const torch::Tensor x = LineBatch({input_bgr}, /*channels_last=*/true).to(nn::WeightType(network));
    nn::FusedOutputs out;
    {
      const std::lock_guard<std::mutex> lock(forward_);
      out = network.forward(x);
    }
    FusedAnalysis analysis;
    analysis.frame = {frame_bgr.cols, frame_bgr.rows};
    const torch::Tensor labels =
        Labels(out.seg_logits, info.classes, input_bgr, frame_bgr, options_.mask_refinement);
    analysis.labels = cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_8UC1, labels.data_ptr<std::uint8_t>()).clone();
    const torch::Tensor probability = torch::sigmoid(out.hough_logits[0]).contiguous();
    for (int64_t k = 0; k < probability.size(0); ++k)
      analysis.hough.push_back(cv::Mat(info.numangle, info.numrho, CV_32F, probability[k].data_ptr<float>()).clone());
    return analysis;
  }

  std::vector<ScoredLine> Lines(const FusedAnalysis& analysis, const std::string& kind) const override {
    return Lines(analysis, kind, options_.decode.threshold);
  }

  std::vector<ScoredLine> Lines(const FusedAnalysis& analysis, const std::string& kind,
                                double threshold) const override {
    const int index = FusedLineKindIndex(kind);
    HoughDecodeOptions decode = options_.decode;
    decode.threshold = threshold;
    return LinesFromHoughMap(analysis.hough.at(static_cast<size_t>(index)), model_.info.grid(), decode,
                             analysis.frame);
  }

  const FusedModelInfo& info() const override { return model_.info; }

 private:
  // The network keeps its convolutions' plans between passes (under forward_).
  mutable FusedModelFile model_;
  FusedModelOptions options_;
  // The network's convolutions keep their oneDNN plans between calls: one
  // forward at a time (fused_model.hpp: concurrent calls wait).
  mutable std::mutex forward_;
};

}  // namespace

std::unique_ptr<FusedModel> LoadFusedNetworkModel(const std::string& path, const FusedModelOptions& options) {
  if (options.precision == Precision::kInt8)
    throw ConfigError("precision int8: the fused model has no int8 calibration (agronav quantize calibrates "
                      "segmentation models); use fp32 or bf16");
  FusedModelFile model = LoadFusedModel(path);
  nn::PrepareForInference(*model.network, /*fold_batchnorm=*/true, /*channels_last=*/true, options.precision);
  return std::make_unique<FusedNetworkModel>(std::move(model), options);
}

}  // namespace agronav

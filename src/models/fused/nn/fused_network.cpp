#include "models/fused/nn/fused_network.hpp"

#include <cassert>
#include <cmath>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav::nn {
namespace {

namespace F = torch::nn::functional;

// Concatenation over the channels of channels-last maps, as a concatenation
// over the last axis of their NHWC views: libtorch 1.13's cat over dim 1 of
// channels-last tensors copies pixel by pixel (3.5 ms for 576 + 8 channels
// at 40x40 against 0.09 here, 2 threads). The result is channels-last.
torch::Tensor CatChannels(const std::vector<torch::Tensor>& maps) {
  std::vector<torch::Tensor> nhwc;
  for (const torch::Tensor& m : maps) nhwc.push_back(m.contiguous(at::MemoryFormat::ChannelsLast).permute({0, 2, 3, 1}));
  return torch::cat(nhwc, 3).permute({0, 3, 1, 2});
}

torch::Tensor ResizeTo(const torch::Tensor& x, int64_t h, int64_t w) {
  if (x.size(2) == h && x.size(3) == w) return x;
  return F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kBilinear).align_corners(false));
}

// Class probabilities averaged over the cells of a coarser map (its size).
torch::Tensor ProbabilitiesAt(const torch::Tensor& probabilities, const torch::Tensor& like) {
  return F::adaptive_avg_pool2d(probabilities, F::AdaptiveAvgPool2dFuncOptions({like.size(2), like.size(3)}));
}

struct Architecture {
  const char* name;
  MobileNetV3Size encoder;
  int output_stride;
  int hough_context_blocks;
};

constexpr Architecture kArchitectures[] = {
    {"fused-mobilenetv3-small", MobileNetV3Size::kSmall, 8, 0},
    {"fused-mobilenetv3-small-os16", MobileNetV3Size::kSmall, 16, 0},
    {"fused-mobilenetv3-small-os16-hough-context", MobileNetV3Size::kSmall, 16, 2},
    {"fused-mobilenetv3-large", MobileNetV3Size::kLarge, 8, 0},
};

const Architecture& ArchitectureOf(const std::string& name) {
  for (const Architecture& a : kArchitectures)
    if (name == a.name) return a;
  throw ConfigError(fmt::format("fused architecture '{}' is not known ({})", name, fmt::join(FusedArchitectures(), ", ")));
}

}  // namespace

bool CanStartFrom(const std::string& architecture, const std::string& start) {
  const Architecture &to = ArchitectureOf(architecture), &from = ArchitectureOf(start);
  return to.encoder == from.encoder && from.hough_context_blocks <= to.hough_context_blocks;
}

const std::vector<std::string>& FusedLineKinds() {
  static const std::vector<std::string> kinds = {"row", "boundary"};
  return kinds;
}

std::vector<std::string> FusedArchitectures() {
  std::vector<std::string> names;
  for (const Architecture& a : kArchitectures) names.emplace_back(a.name);
  return names;
}

HoughContextImpl::HoughContextImpl(int channels, int dilation) {
  depthwise_ = register_module(
      "depthwise", ConvNormAct(ConvNormActOptions{channels, channels, 3, 1, dilation, channels}));
  ConvNormActOptions pointwise{channels, channels, 1};
  pointwise.act = Activation::kNone;
  pointwise_ = register_module("pointwise", ConvNormAct(pointwise));
  torch::NoGradGuard no_grad;
  pointwise_->named_parameters()["bn.weight"].zero_();
}

torch::Tensor HoughContextImpl::forward(const torch::Tensor& x) {
  return pointwise_->ForwardScaledPlus(depthwise_->forward(x), {}, x);
}

// Small on purpose: a Hough map has numangle x numrho cells whatever the
// frame, and its context convolutions cost more than the encoder's last
// stages if they are as wide as the light line network's (32).
FusedLineHeadImpl::FusedLineHeadImpl(int fine_channels, int deep_channels, int num_classes, int numangle, int numrho,
                                     int context_blocks)
    : numangle_(numangle), numrho_(numrho) {
  constexpr int kDeep = 32, kHough = 24;
  deep_ = register_module("deep", ConvNormAct(ConvNormActOptions{deep_channels + num_classes, kDeep, 1}));
  // The fine level's own 1x1 reduction (inside the DHT layer) mixes the 1/4
  // features, the class probabilities and the resized deep map.
  hough_fine_ = register_module("hough_fine", DhtLayer(fine_channels + num_classes + kDeep, kHough, numangle, numrho));
  hough_deep_ = register_module("hough_deep", DhtLayer(kDeep, kHough, numangle, numrho / 2));
  for (int b = 0; b < context_blocks; ++b)
    context_.push_back(register_module("context" + std::to_string(b), HoughContext(2 * kHough, 2 << b)));
  fusion_ = register_module(
      "fusion", torch::nn::Conv2d(torch::nn::Conv2dOptions(2 * kHough, static_cast<int64_t>(FusedLineKinds().size()), 1)));
  InitializeWeights(*deep_);
}

torch::Tensor FusedLineHeadImpl::forward(const std::vector<torch::Tensor>& features, const torch::Tensor& seg_logits) {
  const torch::Tensor& fine = features.at(1);
  const torch::Tensor& deep = features.at(2);
  // The class probabilities in the features' type: the overlay's information,
  // with gradients flowing back into the segmentation head.
  const torch::Tensor probabilities = torch::softmax(seg_logits.to(torch::kFloat), 1).to(deep.scalar_type());
  const torch::Tensor deep_map = deep_->forward(CatChannels({deep, ProbabilitiesAt(probabilities, deep)}));
  const torch::Tensor votes_fine = hough_fine_->forward(
      CatChannels({fine, ProbabilitiesAt(probabilities, fine), ResizeTo(deep_map, fine.size(2), fine.size(3))}));
  const torch::Tensor votes_deep = ResizeTo(hough_deep_->forward(deep_map), numangle_, numrho_);
  torch::Tensor votes = CatChannels({votes_fine, votes_deep});
  for (HoughContext& block : context_) votes = block->forward(votes);
  return fusion_->forward(votes).to(torch::kFloat);
}

void FusedLineHeadImpl::SetOutputPrior(const std::vector<double>& probability) {
  assert(probability.size() == FusedLineKinds().size());
  torch::NoGradGuard no_grad;
  for (size_t k = 0; k < probability.size(); ++k) {
    assert(probability[k] > 0 && probability[k] < 1);
    fusion_->bias[static_cast<int64_t>(k)].fill_(std::log(probability[k] / (1 - probability[k])));
  }
}

FusedNetworkImpl::FusedNetworkImpl(const FusedNetworkOptions& options) : options_(options) {
  if (options.numangle < 4 || options.numrho < 16)
    throw ConfigError("fused network needs numangle >= 4 and numrho >= 16");
  const Architecture& architecture = ArchitectureOf(options.architecture);
  backbone_ = register_module("backbone", MobileNetV3(architecture.encoder, architecture.output_stride));
  const std::vector<int> channels = backbone_->out_channels();
  const std::vector<int> branch = {32, 64};  // the reference LR-ASPP head's, for both sizes
  seg_head_ = register_module("decode_head", LRASPPHead(channels, branch, 128, options.num_classes));
  line_head_ = register_module(
      "line_head", FusedLineHead(channels[1], channels[2], options.num_classes, options.numangle, options.numrho,
                                 architecture.hough_context_blocks));
}

FusedOutputs FusedNetworkImpl::forward(const torch::Tensor& x) {
  const std::vector<torch::Tensor> features = backbone_->forward(x);
  FusedOutputs out;
  out.seg_logits = seg_head_->forward(features);
  out.hough_logits = line_head_->forward(features, out.seg_logits);
  return out;
}

}  // namespace agronav::nn

#include "models/lines/nn/line_network.hpp"

#include <cassert>
#include <cmath>

#include "agronav/error.hpp"
#include "models/lines/nn/deep_hough.hpp"

namespace agronav::nn {
namespace {

torch::Tensor Upsample(const torch::Tensor& x, int64_t h, int64_t w, bool align_corners) {
  if (x.size(2) == h && x.size(3) == w) return x;
  return torch::nn::functional::interpolate(x, torch::nn::functional::InterpolateFuncOptions()
                                                   .size(std::vector<int64_t>{h, w})
                                                   .mode(torch::kBilinear)
                                                   .align_corners(align_corners));
}

ConvNormAct ConvBnRelu(int in, int out, int kernel) {
  return ConvNormAct(ConvNormActOptions{in, out, kernel, 1, 1, 1, true, true, Activation::kReLU});
}

}  // namespace

FpnImpl::FpnImpl(const std::array<int, 4>& in, int channels, bool align_corners)
    : align_corners_(align_corners) {
  for (int i = 0; i < 4; ++i)
    lateral_[i] = register_module("lateral" + std::to_string(i + 2),
                                  torch::nn::Conv2d(torch::nn::Conv2dOptions(in[i], channels, 1)));
  for (int i = 0; i < 3; ++i)
    smooth_[i] = register_module("smooth" + std::to_string(i + 2),
                                 torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, channels, 3).padding(1)));
}

FeaturePyramid FpnImpl::forward(const FeaturePyramid& c) {
  FeaturePyramid p;
  p[3] = lateral_[3]->forward(c[3]);
  torch::Tensor top = p[3];
  for (int i = 2; i >= 0; --i) {
    const torch::Tensor lateral = lateral_[i]->forward(c[i]);
    top = Upsample(top, lateral.size(2), lateral.size(3), align_corners_) + lateral;
    p[i] = smooth_[i]->forward(top);
  }
  return p;
}

DhtLayerImpl::DhtLayerImpl(int in, int out, int numangle, int numrho) : numangle_(numangle), numrho_(numrho) {
  reduce_ = register_module("reduce", ConvBnRelu(in, out, 1));
  context1_ = register_module("context1", ConvBnRelu(out, out, 3));
  context2_ = register_module("context2", ConvBnRelu(out, out, 3));
}

torch::Tensor DhtLayerImpl::forward(const torch::Tensor& x) {
  // The votes add up to hundreds of pixels per bin: summed in float32 even
  // when the convolutions run in bfloat16.
  const torch::Tensor votes = DeepHoughTransform(reduce_->forward(x).to(torch::kFloat), numangle_, numrho_);
  return context2_->forward(context1_->forward(votes.to(x.scalar_type())));
}

LineNetworkImpl::LineNetworkImpl(const LineNetworkOptions& options) : options_(options) {
  if (options.numangle < 4 || options.numrho < 8)
    throw ConfigError("line network needs numangle >= 4 and numrho >= 8");
  backbone_ = register_module("backbone", MakeLineBackbone(options.backbone));
  const bool light = options.backbone == "mobilenetv2";
  // The reference's channel counts: 256 -> 128 per level, 32 -> 32 for MobileNetV2.
  const int fpn_channels = light ? 32 : 256;
  dht_channels_ = light ? 32 : 128;
  fpn_ = register_module("fpn", Fpn(backbone_->channels(), fpn_channels, /*align_corners=*/light));
  InitializeWeights(*fpn_);
  const int divisors[4] = {1, 2, 4, backbone_->output_stride() / 4};
  for (int i = 0; i < 4; ++i) {
    level_numrho_[i] = options.numrho / divisors[i];
    if (level_numrho_[i] < 2)
      throw ConfigError("numrho " + std::to_string(options.numrho) + " is too small for level " + std::to_string(i + 2));
    // The DHT layers keep libtorch's default initialization, as the reference's.
    dht_[i] = register_module("dht" + std::to_string(i + 2),
                              DhtLayer(fpn_channels, dht_channels_, options.numangle, level_numrho_[i]));
  }
  fusion_ = register_module("fusion", torch::nn::Conv2d(torch::nn::Conv2dOptions(4 * dht_channels_, 1, 1)));
}

torch::Tensor LineNetworkImpl::forward(const torch::Tensor& x) {
  const FeaturePyramid p = fpn_->forward(backbone_->forward(x));
  std::vector<torch::Tensor> levels;
  for (int i = 0; i < 4; ++i)
    levels.push_back(Upsample(dht_[i]->forward(p[i]), options_.numangle, options_.numrho, /*align_corners=*/false));
  return fusion_->forward(torch::cat(levels, 1));
}

void LineNetworkImpl::SetOutputPrior(double probability) {
  assert(probability > 0 && probability < 1);
  torch::NoGradGuard no_grad;
  fusion_->bias.fill_(std::log(probability / (1 - probability)));
}

torch::Tensor NormalizeForLines(const torch::Tensor& rgb) {
  const torch::Tensor mean = torch::tensor({0.485f * 255, 0.456f * 255, 0.406f * 255}).view({1, 3, 1, 1});
  const torch::Tensor stdev = torch::tensor({0.229f * 255, 0.224f * 255, 0.225f * 255}).view({1, 3, 1, 1});
  return (rgb.to(torch::kFloat) - mean) / stdev;
}

}  // namespace agronav::nn

// Internal: the Deep Hough line network (algorithms.md, section 2): a
// backbone, an FPN, one DHT layer per level (1x1 conv, Hough voting, two
// context-aware 3x3 convs), upsampling in parameter space and a 1x1 fusion
// to logits [N, 1, numangle, numrho]. No sigmoid: the loss and inference
// apply it.
#pragma once

#include <string>

#include "models/lines/nn/line_backbones.hpp"

namespace agronav::nn {

struct LineNetworkOptions {
  std::string backbone = "mobilenetv2";  // mobilenetv2, resnet18, resnet50
  int numangle = 100;
  int numrho = 100;
};

// Lateral 1x1 convs, a bilinear top-down path and 3x3 smoothing of p4..p2
// (the top-down chain uses the unsmoothed maps; p5 is not smoothed).
class FpnImpl : public torch::nn::Module {
 public:
  FpnImpl(const std::array<int, 4>& in_channels, int channels, bool align_corners);
  FeaturePyramid forward(const FeaturePyramid& c);

 private:
  bool align_corners_;
  std::array<torch::nn::Conv2d, 4> lateral_{nullptr, nullptr, nullptr, nullptr};
  std::array<torch::nn::Conv2d, 3> smooth_{nullptr, nullptr, nullptr};
};
TORCH_MODULE(Fpn);

class DhtLayerImpl : public torch::nn::Module {
 public:
  DhtLayerImpl(int in, int out, int numangle, int numrho);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int numangle_, numrho_;
  ConvNormAct reduce_{nullptr}, context1_{nullptr}, context2_{nullptr};
};
TORCH_MODULE(DhtLayer);

class LineNetworkImpl : public torch::nn::Module {
 public:
  explicit LineNetworkImpl(const LineNetworkOptions& options);
  // x: normalized RGB [N, 3, H, W]; returns logits [N, 1, numangle, numrho].
  torch::Tensor forward(const torch::Tensor& x);
  const LineNetworkOptions& options() const { return options_; }
  LineBackbone& backbone() { return *backbone_; }
  // Channels of every DHT layer, and numrho of each level (p2..p5).
  int dht_channels() const { return dht_channels_; }
  const std::array<int, 4>& level_numrho() const { return level_numrho_; }
  // Sets the fusion bias to logit(probability), probability in (0, 1).
  void SetOutputPrior(double probability);

 private:
  LineNetworkOptions options_;
  int dht_channels_ = 0;
  std::array<int, 4> level_numrho_{};
  std::shared_ptr<LineBackbone> backbone_;
  Fpn fpn_{nullptr};
  std::array<DhtLayer, 4> dht_{nullptr, nullptr, nullptr, nullptr};
  torch::nn::Conv2d fusion_{nullptr};
};
TORCH_MODULE(LineNetwork);

// The ImageNet normalization of the reference: RGB in [0, 1], then mean
// (0.485, 0.456, 0.406) and std (0.229, 0.224, 0.225). Input uint8 NCHW RGB.
torch::Tensor NormalizeForLines(const torch::Tensor& rgb_uint8_nchw);

}  // namespace agronav::nn

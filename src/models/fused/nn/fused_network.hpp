// Internal: the fused navigation network: one encoder pass per frame for
// both the segmentation and the semantic lines.
//
//   MobileNetV3 (LR-ASPP configuration: 1/2, 1/4 and 1/8 features; the
//     -os16 architecture's deepest at 1/16)
//     -> LR-ASPP head -> segmentation logits at 1/2
//     -> line head: the encoder's 1/8 and 1/4 features together with the
//        head's class probabilities (the paper's overlay, learned end to
//        end), one Deep Hough layer at 1/4 (numrho bins) and one at 1/8
//        (numrho / 2), (the -hough-context architecture: residual
//        separable convolutions over both levels' votes, for a wider view
//        of the Hough space), fused to one logit map per line kind:
//        channel 0 row (crop-row centre lines), channel 1 boundary (crop /
//        traversable-ground boundaries).
#pragma once

#include <string>
#include <vector>

#include "models/lines/nn/line_network.hpp"
#include "models/seg/nn/lraspp.hpp"
#include "models/seg/nn/mobilenetv3.hpp"

namespace agronav::nn {

// The line kinds of the fused network's Hough maps, in channel order.
const std::vector<std::string>& FusedLineKinds();

struct FusedNetworkOptions {
  std::string architecture = "fused-mobilenetv3-small";  // FusedArchitectures()
  int num_classes = 8;
  int numangle = 100;
  int numrho = 100;
};

struct FusedOutputs {
  torch::Tensor seg_logits;    // [N, classes, H/2, W/2], the network's type
  torch::Tensor hough_logits;  // [N, kinds, numangle, numrho], float32
};

// x + pointwise(depthwise(x)) over a Hough map: a dilated 3x3 depthwise
// convolution (ReLU), a 1x1 one whose norm's scale starts at 0, so that the
// block starts as the identity and a network without it can be continued.
class HoughContextImpl : public torch::nn::Module {
 public:
  HoughContextImpl(int channels, int dilation);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvNormAct depthwise_{nullptr}, pointwise_{nullptr};
};
TORCH_MODULE(HoughContext);

class FusedLineHeadImpl : public torch::nn::Module {
 public:
  // context_blocks: HoughContext blocks over the votes (dilations 2, 4, ...).
  FusedLineHeadImpl(int fine_channels, int deep_channels, int num_classes, int numangle, int numrho,
                    int context_blocks);
  // features: the encoder's (1/2, 1/4, 1/8); seg_logits at 1/2.
  torch::Tensor forward(const std::vector<torch::Tensor>& features, const torch::Tensor& seg_logits);
  // Sets every kind's fusion bias to the logit of its prior probability.
  void SetOutputPrior(const std::vector<double>& probability);

 private:
  int numangle_, numrho_;
  ConvNormAct deep_{nullptr};
  DhtLayer hough_fine_{nullptr}, hough_deep_{nullptr};
  std::vector<HoughContext> context_;
  torch::nn::Conv2d fusion_{nullptr};
};
TORCH_MODULE(FusedLineHead);

class FusedNetworkImpl : public torch::nn::Module {
 public:
  explicit FusedNetworkImpl(const FusedNetworkOptions& options);
  // x: normalized RGB [N, 3, H, W] (NormalizeForLines).
  FusedOutputs forward(const torch::Tensor& x);
  const FusedNetworkOptions& options() const { return options_; }
  FusedLineHead& line_head() { return line_head_; }

 private:
  FusedNetworkOptions options_;
  MobileNetV3 backbone_{nullptr};
  LRASPPHead seg_head_{nullptr};
  FusedLineHead line_head_{nullptr};
};
TORCH_MODULE(FusedNetwork);

std::vector<std::string> FusedArchitectures();
// Whether training `architecture` can start from the weights of `start`: the
// same encoder (the output stride may differ), and no Hough context block
// that `architecture` lacks (those it has beyond start's begin as the
// identity).
bool CanStartFrom(const std::string& architecture, const std::string& start);

}  // namespace agronav::nn

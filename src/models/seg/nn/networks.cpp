#include "models/seg/nn/networks.hpp"

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "nn/kernels/argmax_of_resized.hpp"
#include "models/seg/nn/hrnet.hpp"
#include "models/seg/nn/lraspp.hpp"
#include "models/seg/nn/mobilenetv3.hpp"
#include "models/seg/nn/resnest.hpp"
#include "models/seg/nn/segformer.hpp"

namespace agronav::nn {
namespace {

// MobileNetV3 + LR-ASPP; logits at 1/2, resized to the input (the reference
// resizes at test time; training here scores the full-size logits too).
class MobileNetV3LRASPP : public SegNetwork {
 public:
  MobileNetV3LRASPP(MobileNetV3Size size, int num_classes) {
    backbone_ = register_module("backbone", MobileNetV3(size));
    const std::vector<int> branch = {32, 64};  // the reference head's branch channels, for both sizes
    head_ = register_module("decode_head", LRASPPHead(backbone_->out_channels(), branch, 128, num_classes));
  }
  torch::Tensor CoarseLogits(const torch::Tensor& x) override { return head_->forward(backbone_->forward(x)); }

 private:
  MobileNetV3 backbone_{nullptr};
  LRASPPHead head_{nullptr};
};

}  // namespace

torch::Tensor SegNetwork::forward(const torch::Tensor& x) { return LogitsAtInputSize(CoarseLogits(x), x); }

torch::Tensor LabelsAt(SegNetwork& network, const torch::Tensor& x, std::array<int64_t, 2> frame) {
  return ArgmaxOfResized(network.CoarseLogits(x), {{x.size(2), x.size(3)}, frame});
}

torch::Tensor SegTrainingLoss(SegNetwork& network, const torch::Tensor& images, const torch::Tensor& labels,
                              const torch::nn::functional::CrossEntropyFuncOptions& options) {
  const SegNetwork::TrainingOutputs out = network.ForwardForTraining(images);
  torch::Tensor loss = torch::nn::functional::cross_entropy(out.logits, labels, options);
  if (out.auxiliary.defined())
    loss = loss + network.AuxiliaryLossWeight() * torch::nn::functional::cross_entropy(out.auxiliary, labels, options);
  return loss;
}

std::vector<std::string> SegArchitectures() {
  return {"mobilenetv3-large-lraspp", "mobilenetv3-small-lraspp", "hrnetv2-w18-fcn", "resnest50-fcn",
          "segformer-b0", "segformer-b2"};
}

std::shared_ptr<SegNetwork> MakeSegNetwork(const std::string& architecture, int num_classes) {
  if (num_classes < 1 || num_classes > 254) throw ConfigError("classes = " + std::to_string(num_classes) + ": must be 1..254");
  if (architecture == "mobilenetv3-large-lraspp")
    return std::make_shared<MobileNetV3LRASPP>(MobileNetV3Size::kLarge, num_classes);
  if (architecture == "mobilenetv3-small-lraspp")
    return std::make_shared<MobileNetV3LRASPP>(MobileNetV3Size::kSmall, num_classes);
  if (architecture == "hrnetv2-w18-fcn") return std::make_shared<HRNetW18FCN>(num_classes);
  if (architecture == "resnest50-fcn") return std::make_shared<ResNeSt50FCN>(num_classes);
  if (architecture == "segformer-b0") return std::make_shared<SegFormer>(SegFormerB0(), num_classes);
  if (architecture == "segformer-b2") return std::make_shared<SegFormer>(SegFormerB2(), num_classes);
  throw ConfigError(
      fmt::format("architecture '{}' is not known ({})", architecture, fmt::join(SegArchitectures(), ", ")));
}

}  // namespace agronav::nn

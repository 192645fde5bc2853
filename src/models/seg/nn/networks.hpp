// Internal: segmentation networks by name. Each maps a normalized RGB batch
// [N, 3, H, W] to logits [N, classes, h, w] at its own output scale, and to
// float32 logits at the input's resolution.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace agronav::nn {

class SegNetwork : public torch::nn::Module {
 public:
  // At the network's output scale (1/2 of the input for LR-ASPP, 1/4 or 1/8
  // for the others), of the network's type: for callers that resize them.
  virtual torch::Tensor CoarseLogits(const torch::Tensor& x) = 0;
  // float32, at the input's resolution.
  torch::Tensor forward(const torch::Tensor& x);
  // Training: the logits and, where the reference trains with one, the
  // logits of an auxiliary head (undefined otherwise), both at input size.
  struct TrainingOutputs {
    torch::Tensor logits, auxiliary;
  };
  virtual TrainingOutputs ForwardForTraining(const torch::Tensor& x) { return {forward(x), {}}; }
  virtual double AuxiliaryLossWeight() const { return 0; }
};

// The training loss: cross-entropy of the logits, plus the auxiliary head's
// cross-entropy times its weight where the network has one.
torch::Tensor SegTrainingLoss(SegNetwork& network, const torch::Tensor& images, const torch::Tensor& labels,
                              const torch::nn::functional::CrossEntropyFuncOptions& options = {});

// Class indices, uint8 [N, H, W], at `frame` = {H, W}: the logits resized
// to the input's size, then to the frame's, then argmax, as the reference
// does at test time; in one pass (ArgmaxOfResized). In inference mode.
torch::Tensor LabelsAt(SegNetwork& network, const torch::Tensor& x, std::array<int64_t, 2> frame);

// Architectures: "mobilenetv3-large-lraspp", "mobilenetv3-small-lraspp",
// "hrnetv2-w18-fcn", "resnest50-fcn", "segformer-b0", "segformer-b2" (the
// transformer teacher).
std::shared_ptr<SegNetwork> MakeSegNetwork(const std::string& architecture, int num_classes);
std::vector<std::string> SegArchitectures();

}  // namespace agronav::nn

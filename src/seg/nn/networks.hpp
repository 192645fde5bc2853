// Internal: segmentation networks by name. Each maps a normalized RGB batch
// [N, 3, H, W] to float32 logits [N, classes, H, W] at the input's resolution.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace agronav::nn {

class SegNetwork : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const torch::Tensor& x) = 0;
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

// Architectures: "mobilenetv3-large-lraspp", "mobilenetv3-small-lraspp",
// "hrnetv2-w18-fcn", "resnest50-fcn", "segformer-b0", "segformer-b2" (the
// transformer teacher).
std::shared_ptr<SegNetwork> MakeSegNetwork(const std::string& architecture, int num_classes);
std::vector<std::string> SegArchitectures();

}  // namespace agronav::nn

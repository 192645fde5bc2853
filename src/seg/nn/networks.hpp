// Internal: segmentation networks by name. Each maps a normalized RGB batch
// [N, 3, H, W] to logits [N, classes, H, W] at the input's resolution.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace agronav::nn {

class SegNetwork : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const torch::Tensor& x) = 0;
};

// Architectures: "mobilenetv3-large-lraspp", "mobilenetv3-small-lraspp",
// "hrnetv2-w18-fcn", "resnest50-fcn", "segformer-b0", "segformer-b2" (the
// transformer teacher).
std::shared_ptr<SegNetwork> MakeSegNetwork(const std::string& architecture, int num_classes);
std::vector<std::string> SegArchitectures();

}  // namespace agronav::nn

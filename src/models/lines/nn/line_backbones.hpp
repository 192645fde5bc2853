// Internal: the feature extractors of the line network (algorithms.md,
// section 2), each giving four maps c2..c5 at strides 4, 8, 16 and
// output_stride():
//   resnet50     bottleneck [3, 4, 6, 3]; layer4 stride 1, multi-grid dilations 2, 4, 8 (the reference)
//   resnet18     basic blocks [2, 2, 2, 2], stride 32
//   mobilenetv2  inverted residuals (expansion 6, ReLU6), stride 32, taps at 24/32/96/320 channels
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nn/layers.hpp"

namespace agronav::nn {

using FeaturePyramid = std::array<torch::Tensor, 4>;

class LineBackbone : public torch::nn::Module {
 public:
  virtual FeaturePyramid forward(const torch::Tensor& x) = 0;
  virtual std::array<int, 4> channels() const = 0;
  virtual int output_stride() const = 0;
};

// Throws ConfigError for an unknown name.
std::shared_ptr<LineBackbone> MakeLineBackbone(const std::string& name);
std::vector<std::string> LineBackbones();

}  // namespace agronav::nn

#include "models/seg/nn/mobilenetv3.hpp"

#include <algorithm>
#include <cassert>

namespace agronav::nn {
namespace {

struct BlockSpec {
  int kernel, mid, out;
  bool se;
  Activation act;
  int stride;
};

constexpr Activation R = Activation::kReLU;
constexpr Activation H = Activation::kHardSwish;

// The reference's architecture tables (kernel, expansion, output, SE, activation, stride).
const std::vector<BlockSpec> kLarge = {
    {3, 16, 16, false, R, 1},  {3, 64, 24, false, R, 2},  {3, 72, 24, false, R, 1},  {5, 72, 40, true, R, 2},
    {5, 120, 40, true, R, 1},  {5, 120, 40, true, R, 1},  {3, 240, 80, false, H, 2}, {3, 200, 80, false, H, 1},
    {3, 184, 80, false, H, 1}, {3, 184, 80, false, H, 1}, {3, 480, 112, true, H, 1}, {3, 672, 112, true, H, 1},
    {5, 672, 160, true, H, 2}, {5, 960, 160, true, H, 1}, {5, 960, 160, true, H, 1},
};
const std::vector<BlockSpec> kSmall = {
    {3, 16, 16, true, R, 2},  {3, 72, 24, false, R, 2}, {3, 88, 24, false, R, 1}, {5, 96, 40, true, H, 2},
    {5, 240, 40, true, H, 1}, {5, 240, 40, true, H, 1}, {5, 120, 48, true, H, 1}, {5, 144, 48, true, H, 1},
    {5, 288, 96, true, H, 2}, {5, 576, 96, true, H, 1}, {5, 576, 96, true, H, 1},
};

}  // namespace

InvertedResidualImpl::InvertedResidualImpl(int in, int mid, int out, int kernel, int stride, int dilation, bool se,
                                           Activation act)
    : residual_(stride == 1 && in == out) {
  if (mid != in) expand_ = register_module("expand_conv", ConvNormAct(ConvNormActOptions{in, mid, 1, 1, 1, 1, true, false, act, true}));
  depthwise_ = register_module("depthwise_conv",
                               ConvNormAct(ConvNormActOptions{mid, mid, kernel, stride, dilation, mid, true, false, act, true}));
  if (se) se_ = register_module("se", SqueezeExcite(mid, MakeDivisible(mid / 4.0)));
  project_ = register_module("linear_conv", ConvNormAct(ConvNormActOptions{mid, out, 1, 1, 1, 1, true, false, Activation::kNone, true}));
}

torch::Tensor InvertedResidualImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = expand_ ? expand_->forward(x) : x;
  y = depthwise_->forward(y);
  return project_->ForwardScaledPlus(y, se_ ? se_->Scale(y) : torch::Tensor(), residual_ ? x : torch::Tensor());
}

MobileNetV3Impl::MobileNetV3Impl(MobileNetV3Size size, int output_stride) {
  assert(output_stride == 8 || output_stride == 16);
  const bool large = size == MobileNetV3Size::kLarge;
  const std::vector<BlockSpec>& specs = large ? kLarge : kSmall;
  // Dilation (output stride 8): Large from layer 7 (2) and 13 (4), Small
  // from 4 (2) and 9 (4); those layers' stride 2 becomes 1. Output stride
  // 16: the first of them keeps its stride 2 (with dilation 2: the stride-8
  // layer's taps), the layers after it dilation 1, from the second on 2.
  const int first_dilated = large ? 7 : 4, second_dilated = large ? 13 : 9;
  const int halving = output_stride == 16 ? 2 : 1;
  layers_ = register_module("layers", torch::nn::ModuleList());
  layers_->push_back(ConvNormAct(ConvNormActOptions{3, 16, 3, 2, 1, 1, true, false, Activation::kHardSwish, true}));
  int in = 16;
  for (size_t i = 0; i < specs.size(); ++i) {
    const int layer = static_cast<int>(i) + 1;
    const BlockSpec& b = specs[i];
    int stride = b.stride, dilation = 1;
    if (layer >= second_dilated) dilation = 4 / halving;
    else if (layer > first_dilated) dilation = 2 / halving;
    else if (layer == first_dilated) dilation = 2;
    if (layer == second_dilated || (layer == first_dilated && output_stride == 8)) stride = 1;
    layers_->push_back(InvertedResidual(in, b.mid, b.out, b.kernel, stride, dilation, b.se, b.act));
    in = b.out;
  }
  const int last = large ? 960 : 576;
  layers_->push_back(ConvNormAct(ConvNormActOptions{in, last, 1, 1, 4, 1, true, false, Activation::kHardSwish, true}));
  out_indices_ = large ? std::vector<int>{1, 3, 16} : std::vector<int>{0, 1, 12};
  out_channels_ = large ? std::vector<int>{16, 24, 960} : std::vector<int>{16, 16, 576};
  InitializeWeights(*this);
}

std::vector<torch::Tensor> MobileNetV3Impl::forward(torch::Tensor x) {
  std::vector<torch::Tensor> outs;
  for (size_t i = 0; i < layers_->size(); ++i) {
    if (auto* c = layers_[i]->as<ConvNormActImpl>()) x = c->forward(x);
    else x = layers_[i]->as<InvertedResidualImpl>()->forward(x);
    if (std::find(out_indices_.begin(), out_indices_.end(), static_cast<int>(i)) != out_indices_.end()) outs.push_back(x);
  }
  return outs;
}

}  // namespace agronav::nn

#include "models/seg/nn/hrnet.hpp"

namespace agronav::nn {
namespace {

constexpr Activation kRelu = Activation::kReLU;
constexpr Activation kNone = Activation::kNone;

ConvNormAct Conv(int in, int out, int kernel, int stride, Activation act) {
  return ConvNormAct(ConvNormActOptions{in, out, kernel, stride, 1, 1, true, false, act});
}

}  // namespace

BasicBlockImpl::BasicBlockImpl(int c) {
  conv1_ = register_module("conv1", Conv(c, c, 3, 1, kRelu));
  conv2_ = register_module("conv2", Conv(c, c, 3, 1, kNone));
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) { return torch::relu(conv2_->forward(conv1_->forward(x)) + x); }

BottleneckImpl::BottleneckImpl(int in, int planes) {
  conv1_ = register_module("conv1", Conv(in, planes, 1, 1, kRelu));
  conv2_ = register_module("conv2", Conv(planes, planes, 3, 1, kRelu));
  conv3_ = register_module("conv3", Conv(planes, 4 * planes, 1, 1, kNone));
  if (in != 4 * planes) downsample_ = register_module("downsample", Conv(in, 4 * planes, 1, 1, kNone));
}

torch::Tensor BottleneckImpl::forward(const torch::Tensor& x) {
  const torch::Tensor identity = downsample_ ? downsample_->forward(x) : x;
  return torch::relu(conv3_->forward(conv2_->forward(conv1_->forward(x))) + identity);
}

HRModuleImpl::HRModuleImpl(const std::vector<int>& channels, int blocks) : channels_(channels) {
  const int n = static_cast<int>(channels.size());
  for (int b = 0; b < n; ++b) {
    torch::nn::Sequential branch;
    for (int k = 0; k < blocks; ++k) branch->push_back(BasicBlock(channels[b]));
    branches_.push_back(register_module("branch" + std::to_string(b), branch));
  }
  fuse_.resize(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      torch::nn::Sequential path;
      if (j > i) {
        path->push_back(Conv(channels[j], channels[i], 1, 1, kNone));  // then upsampled in forward
      } else if (j < i) {
        // i - j stride-2 convolutions; only the last changes the channels and has no ReLU.
        for (int k = 0; k < i - j; ++k) {
          const bool last = k == i - j - 1;
          path->push_back(Conv(channels[j], last ? channels[i] : channels[j], 3, 2, last ? kNone : kRelu));
        }
      }
      fuse_[i].push_back(j == i ? path : register_module("fuse" + std::to_string(i) + "_" + std::to_string(j), path));
    }
  }
}

std::vector<torch::Tensor> HRModuleImpl::forward(std::vector<torch::Tensor> x) {
  const int n = static_cast<int>(channels_.size());
  for (int b = 0; b < n; ++b) x[b] = branches_[b]->forward(x[b]);
  std::vector<torch::Tensor> out;
  for (int i = 0; i < n; ++i) {
    torch::Tensor sum = x[i];
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      torch::Tensor y = fuse_[i][j]->forward(x[j]);
      if (j > i) {
        // As the reference: nearest upsampling by 2^(j - i), then a bilinear
        // resize to the exact size (a no-op unless a side was odd).
        const double factor = static_cast<double>(1 << (j - i));
        y = torch::nn::functional::interpolate(
            y, torch::nn::functional::InterpolateFuncOptions().scale_factor(std::vector<double>{factor, factor}).mode(torch::kNearest));
        y = Resize(y, {x[i].size(2), x[i].size(3)});
      }
      sum = sum + y;
    }
    out.push_back(torch::relu(sum));
  }
  return out;
}

HRNetW18FCN::HRNetW18FCN(int num_classes) {
  stem1_ = register_module("conv1", Conv(3, 64, 3, 2, kRelu));
  stem2_ = register_module("conv2", Conv(64, 64, 3, 2, kRelu));
  layer1_ = register_module("layer1", torch::nn::Sequential(Bottleneck(64, 64), Bottleneck(256, 64), Bottleneck(256, 64),
                                                            Bottleneck(256, 64)));
  const std::vector<std::vector<int>> widths = {{18, 36}, {18, 36, 72}, {18, 36, 72, 144}};
  const std::vector<int> modules = {1, 4, 3};
  std::vector<int> previous = {256};
  for (size_t s = 0; s < widths.size(); ++s) {
    std::vector<torch::nn::Sequential> transition;
    for (size_t b = 0; b < widths[s].size(); ++b) {
      torch::nn::Sequential t;
      if (b < previous.size()) {
        if (previous[b] != widths[s][b]) t->push_back(Conv(previous[b], widths[s][b], 3, 1, kRelu));
      } else {
        t->push_back(Conv(previous.back(), widths[s][b], 3, 2, kRelu));  // a new, coarser branch
      }
      transition.push_back(t->size() ? register_module("transition" + std::to_string(s + 1) + "_" + std::to_string(b), t) : t);
    }
    transitions_.push_back(transition);
    std::vector<HRModule> stage;
    for (int m = 0; m < modules[s]; ++m)
      stage.push_back(register_module("stage" + std::to_string(s + 2) + "_" + std::to_string(m), HRModule(widths[s])));
    stages_.push_back(stage);
    previous = widths[s];
  }
  head_conv_ = register_module("head_conv", Conv(270, 270, 1, 1, kRelu));
  classifier_ = register_module("conv_seg", torch::nn::Conv2d(torch::nn::Conv2dOptions(270, num_classes, 1)));
  InitializeWeights(*this);
}

torch::Tensor HRNetW18FCN::CoarseLogits(const torch::Tensor& input) {
  std::vector<torch::Tensor> x = {layer1_->forward(stem2_->forward(stem1_->forward(input)))};
  for (size_t s = 0; s < stages_.size(); ++s) {
    std::vector<torch::Tensor> next;
    for (size_t b = 0; b < transitions_[s].size(); ++b) {
      // New branches come from the coarsest existing one.
      const torch::Tensor& from = b < x.size() ? x[b] : x.back();
      next.push_back(transitions_[s][b]->size() ? transitions_[s][b]->forward(from) : from);
    }
    for (HRModule& module : stages_[s]) next = module->forward(next);
    x = next;
  }
  std::vector<torch::Tensor> resized;
  for (const torch::Tensor& branch : x) resized.push_back(Resize(branch, {x[0].size(2), x[0].size(3)}));
  return classifier_->forward(head_conv_->forward(torch::cat(resized, 1)));
}

}  // namespace agronav::nn

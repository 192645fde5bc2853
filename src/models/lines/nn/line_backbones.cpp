#include "models/lines/nn/line_backbones.hpp"

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav::nn {
namespace {

ConvNormAct Conv(int in, int out, int kernel, int stride = 1, int dilation = 1, Activation act = Activation::kReLU,
                 int groups = 1) {
  return ConvNormAct(ConvNormActOptions{in, out, kernel, stride, dilation, groups, true, false, act});
}

// A residual block: the body, the shortcut (identity or 1x1 conv + BN), ReLU.
class ResidualBlockImpl : public torch::nn::Module {
 public:
  ResidualBlockImpl(bool bottleneck, int in, int planes, int stride, int dilation) {
    const int out = bottleneck ? planes * 4 : planes;
    body_ = register_module("body", torch::nn::Sequential());
    if (bottleneck) {
      body_->push_back(Conv(in, planes, 1));
      body_->push_back(Conv(planes, planes, 3, stride, dilation));  // the stride sits on the 3x3 conv
      body_->push_back(Conv(planes, out, 1, 1, 1, Activation::kNone));
    } else {
      body_->push_back(Conv(in, planes, 3, stride, dilation));
      body_->push_back(Conv(planes, out, 3, 1, dilation, Activation::kNone));
    }
    if (stride != 1 || in != out) shortcut_ = register_module("downsample", Conv(in, out, 1, stride, 1, Activation::kNone));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return torch::relu(body_->forward(x) + (shortcut_ ? shortcut_->forward(x) : x));
  }

 private:
  torch::nn::Sequential body_{nullptr};
  ConvNormAct shortcut_{nullptr};
};
TORCH_MODULE(ResidualBlock);

class ResNetBackbone : public LineBackbone {
 public:
  // dilations: one per block of layer4 (empty: layer4 at stride 2, no dilation).
  ResNetBackbone(bool bottleneck, const std::array<int, 4>& blocks, const std::vector<int>& layer4_dilations)
      : dilated_(!layer4_dilations.empty()) {
    stem_ = register_module("stem", Conv(3, 64, 7, 2));
    const int expansion = bottleneck ? 4 : 1;
    int in = 64;
    for (int stage = 0; stage < 4; ++stage) {
      const int planes = 64 << stage;
      torch::nn::Sequential layer;
      for (int b = 0; b < blocks[stage]; ++b) {
        int stride = (b == 0 && stage > 0) ? 2 : 1, dilation = 1;
        if (stage == 3 && dilated_) {
          stride = 1;
          dilation = layer4_dilations[b];
        }
        layer->push_back(ResidualBlock(bottleneck, in, planes, stride, dilation));
        in = planes * expansion;
      }
      channels_[stage] = in;
      layers_[stage] = register_module("layer" + std::to_string(stage + 1), layer);
    }
    InitializeWeights(*this);
  }
  FeaturePyramid forward(const torch::Tensor& x) override {
    torch::Tensor y = torch::max_pool2d(stem_->forward(x), 3, 2, 1);
    FeaturePyramid out;
    for (int stage = 0; stage < 4; ++stage) out[stage] = y = layers_[stage]->forward(y);
    return out;
  }
  std::array<int, 4> channels() const override { return channels_; }
  int output_stride() const override { return dilated_ ? 16 : 32; }

 private:
  bool dilated_;
  ConvNormAct stem_{nullptr};
  std::array<torch::nn::Sequential, 4> layers_;
  std::array<int, 4> channels_{};
};

// MobileNetV2 inverted residual: 1x1 expand (ReLU6), 3x3 depthwise (ReLU6),
// 1x1 project (linear); identity shortcut where shapes allow.
class InvertedResidualImpl : public torch::nn::Module {
 public:
  InvertedResidualImpl(int in, int out, int stride, int expansion) : residual_(stride == 1 && in == out) {
    const int hidden = in * expansion;
    body_ = register_module("conv", torch::nn::Sequential());
    if (expansion != 1) body_->push_back(Conv(in, hidden, 1, 1, 1, Activation::kReLU6));
    body_->push_back(Conv(hidden, hidden, 3, stride, 1, Activation::kReLU6, hidden));
    body_->push_back(Conv(hidden, out, 1, 1, 1, Activation::kNone));
  }
  torch::Tensor forward(const torch::Tensor& x) { return residual_ ? x + body_->forward(x) : body_->forward(x); }

 private:
  bool residual_;
  torch::nn::Sequential body_{nullptr};
};
TORCH_MODULE(InvertedResidual);

class MobileNetV2Backbone : public LineBackbone {
 public:
  MobileNetV2Backbone() {
    struct Stage { int expansion, channels, blocks, stride; bool tap; };
    // (t, c, n, s) of MobileNetV2; the pyramid taps the ends of the stride-4, 8, 16 and 32 stages.
    const Stage stages[] = {{1, 16, 1, 1, false}, {6, 24, 2, 2, true},   {6, 32, 3, 2, true}, {6, 64, 4, 2, false},
                            {6, 96, 3, 1, true},  {6, 160, 3, 2, false}, {6, 320, 1, 1, true}};
    stem_ = register_module("stem", Conv(3, 32, 3, 2, 1, Activation::kReLU6));
    int in = 32, tap = 0;
    torch::nn::Sequential part;
    for (const Stage& s : stages) {
      for (int b = 0; b < s.blocks; ++b) {
        part->push_back(InvertedResidual(in, s.channels, b == 0 ? s.stride : 1, s.expansion));
        in = s.channels;
      }
      if (s.tap) {
        channels_[tap] = in;
        parts_[tap] = register_module("part" + std::to_string(tap + 1), part);
        part = torch::nn::Sequential();
        ++tap;
      }
    }
    InitializeWeights(*this);
  }
  FeaturePyramid forward(const torch::Tensor& x) override {
    torch::Tensor y = stem_->forward(x);
    FeaturePyramid out;
    for (int i = 0; i < 4; ++i) out[i] = y = parts_[i]->forward(y);
    return out;
  }
  std::array<int, 4> channels() const override { return channels_; }
  int output_stride() const override { return 32; }

 private:
  ConvNormAct stem_{nullptr};
  std::array<torch::nn::Sequential, 4> parts_;
  std::array<int, 4> channels_{};
};

}  // namespace

std::vector<std::string> LineBackbones() { return {"mobilenetv2", "resnet18", "resnet50"}; }

std::shared_ptr<LineBackbone> MakeLineBackbone(const std::string& name) {
  if (name == "resnet50") return std::make_shared<ResNetBackbone>(true, std::array<int, 4>{3, 4, 6, 3}, std::vector<int>{2, 4, 8});
  if (name == "resnet18") return std::make_shared<ResNetBackbone>(false, std::array<int, 4>{2, 2, 2, 2}, std::vector<int>{});
  if (name == "mobilenetv2") return std::make_shared<MobileNetV2Backbone>();
  throw ConfigError(fmt::format("unknown line backbone '{}' (known: {})", name, fmt::join(LineBackbones(), ", ")));
}

}  // namespace agronav::nn

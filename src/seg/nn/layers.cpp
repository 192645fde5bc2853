#include "layers.hpp"

#include "channel_mean.hpp"
#include "depthwise_nhwc.hpp"

#include <cmath>

namespace agronav::nn {

ConvNormActImpl::ConvNormActImpl(const ConvNormActOptions& o) : options_(o) {
  const int padding = (o.kernel - 1) / 2 * o.dilation;
  conv_ = register_module("conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(o.in, o.out, o.kernel)
                                                        .stride(o.stride)
                                                        .padding(padding)
                                                        .dilation(o.dilation)
                                                        .groups(o.groups)
                                                        .bias(o.bias)));
  if (o.norm) norm_ = register_module("bn", torch::nn::BatchNorm2d(torch::nn::BatchNorm2dOptions(o.out).eps(1e-5)));
}

torch::Tensor ConvNormActImpl::forward(const torch::Tensor& x) { return Apply(x, conv_->weight, {}, true); }

torch::Tensor ConvNormActImpl::ForwardScaledPlus(const torch::Tensor& x, const torch::Tensor& channel_scale,
                                                 const torch::Tensor& residual) {
  const ConvNormActOptions& o = options_;
  if (!channel_scale.defined()) return Apply(x, conv_->weight, residual, true);
  const bool into_weights = !torch::GradMode::is_enabled() && x.size(0) == 1 && o.kernel == 1 && o.groups == 1;
  if (!into_weights) return Apply(x * channel_scale, conv_->weight, residual, true);
  return Apply(x, conv_->weight * channel_scale.view({1, o.in, 1, 1}), residual, false);
}

torch::Tensor ConvNormActImpl::Apply(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& residual,
                                     bool weight_is_fixed) {
  const ConvNormActOptions& o = options_;
  const torch::Tensor& applied_bias = bias();
  const ConvolutionGeometry geometry{o.stride, (o.kernel - 1) / 2 * o.dilation, o.dilation, o.groups};
  // Depthwise convolutions dilated beyond 2 at inference: the NHWC loop (see
  // depthwise_nhwc.hpp); other folded ones through oneDNN directly.
  const bool fast_depthwise = !torch::GradMode::is_enabled() && o.groups == o.in && o.in == o.out && o.dilation > 2 &&
                              x.is_contiguous(at::MemoryFormat::ChannelsLast);
  if (!fast_depthwise && folded() && InferenceConvolution::Accepts(x, weight))
    return inference_.Run(x, weight, applied_bias, geometry, o.act, residual, weight_is_fixed);
  // The loop applies the activation itself where nothing comes between.
  if (fast_depthwise && folded() && !residual.defined())
    return DepthwiseConvNhwc(x, weight, applied_bias, o.stride, geometry.padding, o.dilation, o.act);
  torch::Tensor y = fast_depthwise ? DepthwiseConvNhwc(x, weight, applied_bias, o.stride, geometry.padding, o.dilation)
                                   : torch::conv2d(x, weight, applied_bias, o.stride, geometry.padding, o.dilation, o.groups);
  if (norm_ && !folded_) y = norm_->forward(y);
  if (residual.defined()) y = y + residual;
  return Activate(y, o.act);
}

void ConvNormActImpl::FoldNorm() {
  if (!norm_ || folded_) return;
  torch::NoGradGuard no_grad;
  const torch::Tensor scale = norm_->weight / torch::sqrt(norm_->running_var + norm_->options.eps());
  const torch::Tensor shift = norm_->bias - norm_->running_mean * scale;
  conv_->weight.set_data(conv_->weight * scale.view({-1, 1, 1, 1}));
  folded_bias_ = conv_->options.bias() ? conv_->bias * scale + shift : shift;
  folded_ = true;
}

void ConvNormActImpl::CastFoldedBias(torch::ScalarType type) {
  if (folded_bias_.defined()) folded_bias_ = folded_bias_.to(type);
}

SqueezeExciteImpl::SqueezeExciteImpl(int channels, int squeezed) {
  reduce_ = register_module("conv1", ConvNormAct(ConvNormActOptions{channels, squeezed, 1, 1, 1, 1, false, true, Activation::kReLU}));
  expand_ = register_module(
      "conv2", ConvNormAct(ConvNormActOptions{squeezed, channels, 1, 1, 1, 1, false, true, Activation::kHardSigmoid}));
}

torch::Tensor SqueezeExciteImpl::Scale(const torch::Tensor& x) {
  // At inference, one pass over the map (channel_mean.hpp).
  const torch::Tensor pooled = torch::GradMode::is_enabled() ? torch::adaptive_avg_pool2d(x, {1, 1}) : ChannelMean(x);
  return expand_->forward(reduce_->forward(pooled));
}

void ToChannelsLast(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& p : module.parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(at::MemoryFormat::ChannelsLast));
}

void FoldAllNorms(torch::nn::Module& module) {
  // apply() with a reference visits every module without needing a shared_ptr.
  module.apply([](torch::nn::Module& m) {
    if (auto* block = m.as<ConvNormActImpl>()) block->FoldNorm();
  });
}

void PrepareForInference(torch::nn::Module& module, bool fold_batchnorm, bool channels_last, Precision precision) {
  module.eval();
  torch::NoGradGuard no_grad;
  if (fold_batchnorm) {
    FoldAllNorms(module);
    module.apply([](torch::nn::Module& m) {
      if (auto* fusing = dynamic_cast<FusesForInference*>(&m)) fusing->Fuse();
    });
  }
  for (auto& p : module.parameters()) p.set_requires_grad(false);
  if (precision == Precision::kBFloat16) {
    module.to(torch::kBFloat16);
    module.apply([](torch::nn::Module& m) {
      if (auto* block = m.as<ConvNormActImpl>()) block->CastFoldedBias(torch::kBFloat16);
    });
  }
  // After the cast: to() may hand back contiguous (NCHW) copies.
  if (channels_last) ToChannelsLast(module);
  const torch::ScalarType type = WeightType(module);
  const at::MemoryFormat format = channels_last ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous;
  module.apply([&](torch::nn::Module& m) {
    if (auto* fusing = dynamic_cast<FusesForInference*>(&m)) fusing->ConvertFused(type, format);
  });
}

torch::ScalarType WeightType(const torch::nn::Module& module) {
  const auto parameters = module.parameters();
  return parameters.empty() ? torch::kFloat : parameters.front().scalar_type();
}

void InitializeWeights(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  // Called from constructors, before a shared_ptr owns the module: apply()
  // with a reference works there, modules() does not.
  module.apply([](torch::nn::Module& m) {
    if (auto* conv = m.as<torch::nn::Conv2dImpl>()) {
      torch::nn::init::kaiming_normal_(conv->weight, 0.0, torch::kFanOut, torch::kReLU);
      if (conv->options.bias()) torch::nn::init::zeros_(conv->bias);
    } else if (auto* bn = m.as<torch::nn::BatchNorm2dImpl>()) {
      torch::nn::init::ones_(bn->weight);
      torch::nn::init::zeros_(bn->bias);
    }
  });
}

int MakeDivisible(double value, int divisor) {
  int rounded = std::max(divisor, static_cast<int>(value + divisor / 2.0) / divisor * divisor);
  if (rounded < 0.9 * value) rounded += divisor;
  return rounded;
}

torch::Tensor Resize(const torch::Tensor& x, torch::IntArrayRef size) {
  if (x.size(2) == size[0] && x.size(3) == size[1]) return x;
  return torch::nn::functional::interpolate(
      x, torch::nn::functional::InterpolateFuncOptions()
             .size(std::vector<int64_t>(size.begin(), size.end()))
             .mode(torch::kBilinear)
             .align_corners(false));
}

torch::Tensor LogitsAtInputSize(const torch::Tensor& logits, const torch::Tensor& input) {
  return Resize(logits.to(torch::kFloat), {input.size(2), input.size(3)});
}

}  // namespace agronav::nn

#include "nn/layers.hpp"

#include "nn/kernels/channel_mean.hpp"
#include "nn/kernels/depthwise_nhwc.hpp"
#include "nn/kernels/excitation_scale.hpp"
#include "nn/kernels/quantized_map.hpp"
#include "nn/synchronized_batch_norm.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

#include "agronav/error.hpp"

namespace agronav::nn {
namespace {

thread_local int active_recorders = 0;

float LargestMagnitude(const torch::Tensor& t) {
  return t.is_floating_point() ? t.detach().abs().max().item<float>() : 0.0f;
}

}  // namespace

CalibrationRecorder::CalibrationRecorder() { ++active_recorders; }
CalibrationRecorder::~CalibrationRecorder() { --active_recorders; }
bool CalibrationActive() { return active_recorders > 0; }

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

torch::Tensor ConvNormActImpl::forward(const torch::Tensor& x) { return Apply(x, {}, {}); }

torch::Tensor ConvNormActImpl::ForwardScaledPlus(const torch::Tensor& x, const torch::Tensor& channel_scale,
                                                 const torch::Tensor& residual) {
  const ConvNormActOptions& o = options_;
  const bool into_weights = !channel_scale.defined() ||
                            (!torch::GradMode::is_enabled() && x.size(0) == 1 && o.kernel == 1 && o.groups == 1);
  if (into_weights) return Apply(x, residual, channel_scale);
  return Apply(Values(x, conv_->weight.scalar_type()) * channel_scale, residual, {});
}

torch::Tensor ConvNormActImpl::Apply(const torch::Tensor& x, const torch::Tensor& residual,
                                     const torch::Tensor& channel_scale) {
  const ConvNormActOptions& o = options_;
  const torch::Tensor& weight = conv_->weight;
  const torch::Tensor& applied_bias = bias();
  const ConvolutionGeometry geometry{o.stride, (o.kernel - 1) / 2 * o.dilation, o.dilation, o.groups};
  const bool calibrating = CalibrationActive() && o.int8;
  if (calibrating) {
    ++calibration_calls_;
    FoldIntoRange(ranges_.input, x);
  }
  if (int8_) {
    // A float map into an int8 layer (the network's input) is rounded here.
    const torch::Tensor q = x.is_quantized() ? x : QuantizeMap(x, Int8Scale(ranges_.input, false));
    return inference_.Run(q, weight, applied_bias, geometry, o.act, residual, channel_scale,
                          Int8Scale(ranges_.output, NeverNegative(o.act)));
  }
  // Depthwise convolutions dilated beyond 2 at inference: the NHWC loop (see
  // depthwise_nhwc.hpp); other folded ones through oneDNN directly.
  const bool fast_depthwise = !torch::GradMode::is_enabled() && o.groups == o.in && o.in == o.out && o.dilation > 2 &&
                              !x.is_quantized() && x.is_contiguous(at::MemoryFormat::ChannelsLast);
  torch::Tensor y;
  if (!fast_depthwise && folded() && InferenceConvolution::Accepts(x, weight)) {
    y = inference_.Run(x, weight, applied_bias, geometry, o.act, residual, channel_scale);
  } else if (fast_depthwise && folded() && !residual.defined()) {
    // The loop applies the activation itself where nothing comes between.
    y = DepthwiseConvNhwc(x, weight, applied_bias, o.stride, geometry.padding, o.dilation, o.act);
  } else {
    const torch::Tensor w = channel_scale.defined() ? weight * channel_scale.view({1, o.in, 1, 1}) : weight;
    y = fast_depthwise ? DepthwiseConvNhwc(x, w, applied_bias, o.stride, geometry.padding, o.dilation)
                       : torch::conv2d(Values(x, w.scalar_type()), w, applied_bias, o.stride, geometry.padding, o.dilation, o.groups);
    if (norm_ && !folded_)
      y = is_training() && BatchNormSynchronized() ? SynchronizedBatchNorm(y, *norm_) : norm_->forward(y);
    if (residual.defined()) y = y + Values(residual, y.scalar_type());
    y = Activate(y, o.act);
  }
  if (calibrating) FoldIntoRange(ranges_.output, y);
  return y;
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

void ConvNormActImpl::EnableInt8() {
  assert(folded() && options_.int8 && ranges_.output > 0);
  int8_ = true;
}

void ConvNormActImpl::ObserveOutput(const torch::Tensor& y) {
  if (!CalibrationActive() || !options_.int8) return;
  ++calibration_calls_;
  FoldIntoRange(ranges_.output, y);
}

void ConvNormActImpl::FoldIntoRange(float& range, const torch::Tensor& t) const {
  range += (LargestMagnitude(t) - range) / calibration_calls_;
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
  if (torch::GradMode::is_enabled())
    return expand_->forward(reduce_->forward(torch::adaptive_avg_pool2d(x, {1, 1}).to(reduce_->weight().scalar_type())));
  // At inference, one pass over the map (channel_mean.hpp) and one small loop
  // for the two layers (excitation_scale.hpp).
  return ExcitationScale(ChannelMean(x), reduce_->weight(), reduce_->bias(), expand_->weight(), expand_->bias());
}

void ToChannelsLast(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& p : module.parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(at::MemoryFormat::ChannelsLast));
}

namespace {
void CopyByName(const torch::OrderedDict<std::string, torch::Tensor>& source,
                torch::OrderedDict<std::string, torch::Tensor> target) {
  for (const auto& item : source) {
    const torch::Tensor* found = target.find(item.key());
    if (!found || !found->sizes().equals(item.value().sizes()))
      throw std::invalid_argument("'" + item.key() + "' has no namesake of its shape in the target network");
    found->copy_(item.value());
  }
}
}  // namespace

void CopyWeights(const torch::nn::Module& from, torch::nn::Module& to) {
  assert(from.parameters().size() == to.parameters().size() && from.buffers().size() == to.buffers().size());
  CopyWeightsInto(from, to);
}

void CopyWeightsInto(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  CopyByName(from.named_parameters(), to.named_parameters());
  CopyByName(from.named_buffers(), to.named_buffers());
}

void BlendWeightsInto(const torch::nn::Module& from, double share, torch::nn::Module& to) {
  assert(share >= 0 && share <= 1);
  torch::NoGradGuard no_grad;
  auto blend = [share](const torch::OrderedDict<std::string, torch::Tensor>& source,
                       const torch::OrderedDict<std::string, torch::Tensor>& target) {
    if (source.size() != target.size())
      throw std::invalid_argument("the networks differ: " + std::to_string(source.size()) + " against " +
                                  std::to_string(target.size()) + " tensors");
    for (const auto& item : source) {
      const torch::Tensor* found = target.find(item.key());
      if (!found || !found->sizes().equals(item.value().sizes()))
        throw std::invalid_argument("'" + item.key() + "' has no namesake of its shape in the other network");
      if (found->is_floating_point()) found->lerp_(item.value().to(found->dtype()), share);
    }
  };
  blend(from.named_parameters(), to.named_parameters());
  blend(from.named_buffers(), to.named_buffers());
}

std::map<std::string, ActivationRanges> Int8Ranges(torch::nn::Module& module) {
  std::map<std::string, ActivationRanges> ranges;
  for (const auto& item : module.named_modules())
    if (const auto* conv = item.value()->as<ConvNormActImpl>(); conv && conv->int8_capable())
      ranges[item.key()] = conv->ranges();
  return ranges;
}

void SetInt8Ranges(torch::nn::Module& module, const std::map<std::string, ActivationRanges>& ranges) {
  const auto modules = module.named_modules();
  for (const auto& [path, range] : ranges) {
    const auto* found = modules.find(path);
    auto* conv = found ? (*found)->as<ConvNormActImpl>() : nullptr;
    if (!conv || !conv->int8_capable()) throw std::invalid_argument("no int8 layer '" + path + "' in the network");
    conv->set_ranges(range);
  }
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
  if (precision == Precision::kInt8) {
    if (!fold_batchnorm) throw ConfigError("int8 inference needs the norms folded");
    // Without int8 dot products the calibrated layers stay float
    // (precision.hpp): checked all the same, so that a model's fitness for
    // int8 does not depend on the CPU.
    const bool int8_layers = CpuHasInt8DotProducts();
    int calibrated = 0;
    module.apply([&](torch::nn::Module& m) {
      if (auto* conv = m.as<ConvNormActImpl>(); conv && conv->int8_capable() && conv->ranges().output > 0) {
        if (int8_layers) conv->EnableInt8();
        ++calibrated;
      }
    });
    if (calibrated == 0)
      throw ConfigError("the network has no int8 calibration (made by `agronav quantize`, for MobileNetV3 networks)");
    precision = FloatPrecision(precision);
  }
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

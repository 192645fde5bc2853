#include "nn/inference_convolution.hpp"

#include <ATen/record_function.h>
#include <dnnl.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "agronav/cpu_isa.hpp"
#include "agronav/precision.hpp"
#include "nn/kernels/int8_weights.hpp"
#include "nn/kernels/quantized_map.hpp"
#include "nn/packed_int8_weights.hpp"

namespace agronav::nn {
namespace {

using Dims = dnnl::memory::dims;
using DataType = dnnl::memory::data_type;
using Tag = dnnl::memory::format_tag;

// libtorch loads the same libdnnl; this engine is ours, its kernels shared.
const dnnl::engine& Engine() {
  static const dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

dnnl::stream& Stream() {
  thread_local dnnl::stream stream(Engine());
  return stream;
}

DataType TypeOf(const torch::Tensor& t) {
  switch (t.scalar_type()) {
    case torch::kBFloat16: return DataType::bf16;
    case torch::kQUInt8: return DataType::u8;
    case torch::kQInt8:
    case torch::kChar: return DataType::s8;
    default: return DataType::f32;
  }
}

float ScaleOf(const torch::Tensor& t) { return t.defined() && t.is_quantized() ? static_cast<float>(t.q_scale()) : 0.0f; }

Dims SizesOf(const torch::Tensor& t) { return Dims(t.sizes().begin(), t.sizes().end()); }

// The weights as libtorch holds them ([O, I/g, K, K], any strides), in
// oneDNN's grouped form [g, O/g, I/g, K, K] where groups > 1.
dnnl::memory::desc StoredWeights(const torch::Tensor& w, int64_t groups) {
  const Dims s(w.strides().begin(), w.strides().end());
  if (groups == 1) return {SizesOf(w), TypeOf(w), s};
  return {{groups, w.size(0) / groups, w.size(1), w.size(2), w.size(3)}, TypeOf(w),
          {s[0] * (w.size(0) / groups), s[0], s[1], s[2], s[3]}};
}

dnnl::memory::desc AnyLayout(const dnnl::memory::desc& d) { return {d.dims(), d.data_type(), Tag::any}; }

void AppendActivation(dnnl::post_ops& ops, Activation act) {
  using A = dnnl::algorithm;
  switch (act) {
    case Activation::kNone: return;
    case Activation::kReLU: ops.append_eltwise(1.0f, A::eltwise_relu, 0.0f, 0.0f); return;
    case Activation::kReLU6: ops.append_eltwise(1.0f, A::eltwise_clip, 0.0f, 6.0f); return;
    case Activation::kHardSwish: ops.append_eltwise(1.0f, A::eltwise_hardswish, 0.0f, 0.0f); return;
    case Activation::kHardSigmoid:  // clip(x / 6 + 1/2, 0, 1)
      ops.append_eltwise(1.0f, A::eltwise_linear, 1.0f / 6.0f, 0.5f);
      ops.append_eltwise(1.0f, A::eltwise_clip, 0.0f, 1.0f);
      return;
    case Activation::kSigmoid: ops.append_eltwise(1.0f, A::eltwise_logistic, 0.0f, 0.0f); return;
  }
}

std::vector<int64_t> OutputSizes(const torch::Tensor& x, const torch::Tensor& weight, const ConvolutionGeometry& g) {
  const auto extent = [&](int64_t size, int64_t kernel) {
    return (size + 2 * g.padding - g.dilation * (kernel - 1) - 1) / g.stride + 1;
  };
  return {x.size(0), weight.size(0), extent(x.size(2), weight.size(2)), extent(x.size(3), weight.size(3))};
}

// The oneDNN implementations left to libtorch: the reference kernels; the
// convolutions over the reference gemm ("gemm:ref", all that aarch64 without
// SVE gets: slower than libtorch's, and 60-90% off with a fused residual
// under qemu as a Cortex-A76); and the SVE depthwise kernels (a dilated 5x5
// with hard-swish 88% off under qemu's SVE-512; no SVE hardware here to
// tell whether qemu or oneDNN is at fault).
bool Refused(const std::string& implementation) {
  return implementation.rfind("ref", 0) == 0 || implementation.find(":ref") != std::string::npos ||
         implementation.rfind("jit_dw:sve", 0) == 0;
}

}  // namespace

struct InferenceConvolution::Plan {
  // What the plan was made for.
  std::vector<int64_t> input_sizes, weight_sizes;
  DataType type = DataType::undef;
  bool with_bias = false, with_residual = false;
  Activation act = Activation::kNone;
  int64_t stride = 0, padding = 0, dilation = 0, groups = 0;
  bool scaled_input = false;
  float x_scale = 0, residual_scale = 0, output_scale = 0;  // int8 maps' scales (0: float)
  // The weights last reordered (without an input scale only).
  const void* packed_from = nullptr;
  int64_t packed_version = -1;
  // int8: the weights' scale per output channel, and the bias in units of the
  // int32 sums (oneDNN adds it before scaling them).
  torch::Tensor weight_scales, int8_bias;
  const void* scales_from = nullptr;  // the weights they were computed from
  int64_t scales_version = -1;

  bool through_onednn = false;
  bool fuses_residual = false;  // else the add and the activation run after it
  std::vector<int64_t> output_sizes;
  dnnl::memory::desc src, dst, bias;
  dnnl::convolution_forward primitive;
  dnnl::memory packed_weights;
  dnnl::memory::desc stored_weights;
  dnnl::reorder pack;                               // unless direct_pack
  std::unique_ptr<PackedInt8Weights> direct_pack;  // int8 1x1 weights written without the reorder, where taken
  std::string implementation;

  bool int8() const { return x_scale > 0; }

  // The weights as they are handed to the reorder; the same layout on every
  // call, as the reorder was made for it.
  torch::Tensor WeightsToPack(const torch::Tensor& w, const torch::Tensor& input_scale) const {
    if (int8()) return Int8Weights(w, input_scale, weight_scales);
    if (!input_scale.defined()) return w;
    return (w * input_scale.view({1, -1, 1, 1}).to(w.scalar_type())).contiguous(w.suggest_memory_format());
  }

  // An int8 plan's scales come from the weights: other weights, a new plan.
  bool Matches(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, const ConvolutionGeometry& g,
               Activation a, const torch::Tensor& r, const torch::Tensor& in_scale, float out_scale) const {
    return x.sizes() == input_sizes && w.sizes() == weight_sizes && TypeOf(x) == type && b.defined() == with_bias &&
           r.defined() == with_residual && a == act && g.stride == stride && g.padding == padding &&
           g.dilation == dilation && g.groups == groups && in_scale.defined() == scaled_input &&
           ScaleOf(x) == x_scale && ScaleOf(r) == residual_scale && out_scale == output_scale &&
           (!int8() || (w.data_ptr() == scales_from && w._version() == scales_version));
  }
};

InferenceConvolution::InferenceConvolution() = default;
InferenceConvolution::~InferenceConvolution() = default;
InferenceConvolution::InferenceConvolution(InferenceConvolution&&) noexcept = default;
InferenceConvolution& InferenceConvolution::operator=(InferenceConvolution&&) noexcept = default;

bool InferenceConvolution::Accepts(const torch::Tensor& x, const torch::Tensor& weight) {
  const auto type = x.scalar_type(), weight_type = weight.scalar_type();
  const bool float_weights = weight_type == torch::kFloat || weight_type == torch::kBFloat16;
  const bool types = x.is_quantized() ? x.qscheme() == at::kPerTensorAffine && x.q_zero_point() == 0 && float_weights
                                      : float_weights && type == weight_type;
  return !torch::GradMode::is_enabled() && x.device().is_cpu() && x.dim() == 4 && weight.dim() == 4 && types &&
         x.is_contiguous(at::MemoryFormat::ChannelsLast);
}

std::string InferenceConvolution::Implementation() const {
  return plan_ && plan_->through_onednn ? plan_->implementation : "";
}

torch::Tensor ConvolutionThroughLibtorch(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                         const ConvolutionGeometry& g, Activation act, const torch::Tensor& residual,
                                         const torch::Tensor& input_scale, float output_scale) {
  const auto values = [&](const torch::Tensor& t) { return Values(t, weight.scalar_type()); };
  torch::Tensor w;
  if (x.is_quantized()) {  // the int8 kernels' weights
    const torch::Tensor scales = Int8WeightScales(weight);
    w = (Int8Weights(weight, input_scale, scales).to(torch::kFloat) * scales.view({-1, 1, 1, 1})).to(weight.scalar_type());
  } else {
    w = input_scale.defined() ? weight * input_scale.view({1, -1, 1, 1}).to(weight.scalar_type()) : weight;
  }
  torch::Tensor y = torch::conv2d(values(x), w, bias, g.stride, g.padding, g.dilation, g.groups);
  if (residual.defined()) y = torch::GradMode::is_enabled() ? y + values(residual) : y.add_(values(residual));
  y = Activate(y, act);
  if (!x.is_quantized()) return y;
  if (output_scale <= 0) return y.contiguous(at::MemoryFormat::ChannelsLast);
  return torch::quantize_per_tensor(y.to(torch::kFloat), output_scale, 0,
                                    NeverNegative(act) ? torch::kQUInt8 : torch::kQInt8)
      .contiguous(at::MemoryFormat::ChannelsLast);
}

torch::Tensor InferenceConvolution::Run(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                        const ConvolutionGeometry& g, Activation act, const torch::Tensor& residual,
                                        const torch::Tensor& input_scale, float output_scale) {
  const auto through_libtorch = [&] {
    return ConvolutionThroughLibtorch(x, weight, bias, g, act, residual, input_scale, output_scale);
  };
  // A residual of another shape broadcasts: libtorch's add does that. An
  // int8 residual goes with an int8 x only, and the other way round.
  if (!Accepts(x, weight) || (residual.defined() && residual.sizes() != c10::IntArrayRef(OutputSizes(x, weight, g))) ||
      (residual.defined() && residual.is_quantized() != x.is_quantized()))
    return through_libtorch();
  const torch::Tensor w = weight.is_contiguous() || weight.is_contiguous(at::MemoryFormat::ChannelsLast)
                              ? weight
                              : weight.contiguous();
  if (!plan_ || !plan_->Matches(x, w, bias, g, act, residual, input_scale, output_scale)) {
    plan_ = std::make_unique<Plan>();
    Plan& p = *plan_;
    p.input_sizes = x.sizes().vec();
    p.weight_sizes = w.sizes().vec();
    p.type = TypeOf(x);
    p.with_bias = bias.defined();
    p.with_residual = residual.defined();
    p.act = act;
    p.stride = g.stride;
    p.padding = g.padding;
    p.dilation = g.dilation;
    p.groups = g.groups;
    p.scaled_input = input_scale.defined();
    p.x_scale = ScaleOf(x);
    p.residual_scale = ScaleOf(residual);
    p.output_scale = output_scale;
    p.output_sizes = OutputSizes(x, w, g);
    p.src = dnnl::memory::desc(SizesOf(x), p.type, Tag::nhwc);
    const DataType float_type = TypeOf(w);
    // The residual as it is handed over below: a float one in x's type.
    const DataType residual_type = residual.defined() && residual.is_quantized() ? TypeOf(residual) : p.type;
    const DataType dst_type = !p.int8()                ? p.type
                              : output_scale <= 0      ? float_type
                              : NeverNegative(act)     ? DataType::u8
                                                       : DataType::s8;
    p.dst = dnnl::memory::desc(p.output_sizes, dst_type, Tag::nhwc);
    dnnl::primitive_attr attr;
    if (p.int8()) {
      p.weight_scales = Int8WeightScales(w);
      p.scales_from = w.data_ptr();
      p.scales_version = w._version();
      // The int32 sums times x's and the weights' scales are the values; a
      // residual is added in its own units, then everything is in values.
      const torch::Tensor sums_scale = p.weight_scales * p.x_scale;
      if (p.with_bias) p.int8_bias = (bias.to(torch::kFloat) / sums_scale).contiguous();
      const torch::Tensor output_scales = p.with_residual ? sums_scale / p.residual_scale : sums_scale;
      attr.set_output_scales(1 << 1, std::vector<float>(output_scales.data_ptr<float>(),
                                                        output_scales.data_ptr<float>() + output_scales.numel()));
    }
    p.stored_weights = StoredWeights(p.WeightsToPack(w, input_scale), g.groups);
    if (p.with_bias) p.bias = dnnl::memory::desc({w.size(0)}, p.int8() ? DataType::f32 : TypeOf(bias), Tag::a);
    const dnnl::convolution_forward::desc desc(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct, p.src, AnyLayout(p.stored_weights),
        p.bias, p.dst, {g.stride, g.stride}, {g.dilation - 1, g.dilation - 1}, {g.padding, g.padding},
        {g.padding, g.padding});
    // The residual add must come before the activation; where oneDNN has no
    // fast kernel with it, the add and the activation run after (float
    // maps only: an int8 plan without one goes through libtorch).
    // oneDNN 2.6 adds a fused residual wrongly in its depthwise kernels below
    // AVX2 for float maps (88% off on SSE4.1) and without VNNI for int8 ones
    // (measured, tests/seg/inference_convolution_test.cpp on the forced
    // routes): there the add runs after the convolution.
    const bool grouped_sum_is_exact = p.int8() ? CpuHasInt8DotProducts() : ActiveIsa() >= Isa::kAvx2;
    for (const bool fuse_residual : {true, false}) {
      if (fuse_residual && !p.with_residual) continue;
      if (fuse_residual && g.groups > 1 && !grouped_sum_is_exact) continue;
      if (!fuse_residual && p.with_residual && p.int8()) break;
      dnnl::post_ops ops;
      // int8: a factor still to apply to the scaled sums (the residual's
      // units, the output's scale), merged into one linear post-op.
      float factor = 1;
      if (fuse_residual) {
        ops.append_binary(dnnl::algorithm::binary_add, dnnl::memory::desc(p.output_sizes, residual_type, Tag::nhwc));
        if (p.int8()) factor = p.residual_scale;
      }
      if ((fuse_residual || !p.with_residual) && act != Activation::kNone) {
        if (factor != 1) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_linear, factor, 0.0f);
        factor = 1;
        AppendActivation(ops, act);
      }
      if (p.int8() && output_scale > 0) factor /= output_scale;
      if (factor != 1) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_linear, factor, 0.0f);
      // oneDNN 2.6's int8 kernels give wrong results with more than two
      // post-ops (measured: binary add + two linear ops saturate the output).
      if (p.int8() && ops.len() > 2) break;
      attr.set_post_ops(ops);
      try {
        const dnnl::convolution_forward::primitive_desc pd(desc, attr, Engine());
        p.implementation = pd.impl_info_str();
        if (Refused(p.implementation)) continue;
        p.primitive = dnnl::convolution_forward(pd);
        p.packed_weights = dnnl::memory(pd.weights_desc(), Engine());
        if (p.int8() && g.groups == 1 && w.size(2) == 1 && w.size(3) == 1) {
          p.direct_pack = std::make_unique<PackedInt8Weights>(pd.weights_desc());
          if (!p.direct_pack->Taken()) p.direct_pack.reset();
        }
        if (!p.direct_pack)
          p.pack = dnnl::reorder(dnnl::reorder::primitive_desc(Engine(), p.stored_weights, Engine(), pd.weights_desc()));
        p.fuses_residual = fuse_residual;
        p.through_onednn = true;
        break;
      } catch (const dnnl::error&) {
        // unsupported combination: try the next, or libtorch
      }
    }
  }
  Plan& p = *plan_;
  if (!p.through_onednn) return through_libtorch();
  RECORD_FUNCTION("agronav::InferenceConvolution", std::vector<c10::IValue>({x}));

  if (p.scaled_input || p.packed_from != w.data_ptr() || p.packed_version != w._version()) {
    const torch::Tensor stored = p.WeightsToPack(w, input_scale);
    if (p.direct_pack) {
      p.direct_pack->Write(stored.data_ptr<std::int8_t>(), p.packed_weights.get_data_handle());
    } else {
      dnnl::memory from(p.stored_weights, Engine(), stored.data_ptr());
      p.pack.execute(Stream(), from, p.packed_weights);
    }
    p.packed_from = p.scaled_input ? nullptr : w.data_ptr();
    p.packed_version = p.scaled_input ? -1 : w._version();
  }
  const bool int8_output = p.int8() && p.output_scale > 0;
  torch::Tensor y = int8_output ? EmptyInt8(p.output_sizes, p.output_scale, NeverNegative(act))
                                : torch::empty(p.output_sizes, torch::dtype(p.int8() ? w.scalar_type() : x.scalar_type())
                                                                   .memory_format(at::MemoryFormat::ChannelsLast));
  const torch::Tensor r = !residual.defined() || !p.fuses_residual ? torch::Tensor()
                          : residual.is_quantized()               ? residual.contiguous(at::MemoryFormat::ChannelsLast)
                                                    : residual.to(x.scalar_type()).contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor b = !bias.defined() ? bias : p.int8() ? p.int8_bias : bias.contiguous();
  std::unordered_map<int, dnnl::memory> args{
      {DNNL_ARG_SRC, dnnl::memory(p.src, Engine(), x.data_ptr())},
      {DNNL_ARG_WEIGHTS, p.packed_weights},
      {DNNL_ARG_DST, dnnl::memory(p.dst, Engine(), y.data_ptr())}};
  if (b.defined()) args.emplace(DNNL_ARG_BIAS, dnnl::memory(p.bias, Engine(), b.data_ptr()));
  if (r.defined())
    args.emplace(DNNL_ARG_ATTR_MULTIPLE_POST_OP(0) | DNNL_ARG_SRC_1,
                 dnnl::memory(dnnl::memory::desc(p.output_sizes, TypeOf(r), Tag::nhwc), Engine(), r.data_ptr()));
  p.primitive.execute(Stream(), args);
  Stream().wait();
  if (p.with_residual && !p.fuses_residual) return Activate(y.add_(residual), act);
  return y;
}

}  // namespace agronav::nn

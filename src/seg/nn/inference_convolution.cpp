#include "inference_convolution.hpp"

#include <ATen/record_function.h>
#include <dnnl.hpp>

#include <utility>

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

DataType TypeOf(const torch::Tensor& t) { return t.scalar_type() == torch::kBFloat16 ? DataType::bf16 : DataType::f32; }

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

bool IsReference(const std::string& implementation) { return implementation.rfind("ref", 0) == 0; }

}  // namespace

struct InferenceConvolution::Plan {
  // What the plan was made for.
  std::vector<int64_t> input_sizes, weight_sizes;
  DataType type = DataType::undef;
  bool with_bias = false, with_residual = false;
  Activation act = Activation::kNone;
  int64_t stride = 0, padding = 0, dilation = 0, groups = 0;
  // The weights last reordered (fixed weights only).
  const void* packed_from = nullptr;
  int64_t packed_version = -1;

  bool through_onednn = false;
  bool fuses_residual = false;  // else the add and the activation run after it
  std::vector<int64_t> output_sizes;
  dnnl::memory::desc src, dst, bias;
  dnnl::convolution_forward primitive;
  dnnl::memory packed_weights;
  dnnl::memory::desc stored_weights;
  dnnl::reorder pack;
  std::string implementation;

  bool Matches(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, const ConvolutionGeometry& g,
               Activation a, const torch::Tensor& r) const {
    return x.sizes() == input_sizes && w.sizes() == weight_sizes && TypeOf(x) == type && b.defined() == with_bias &&
           r.defined() == with_residual && a == act && g.stride == stride && g.padding == padding &&
           g.dilation == dilation && g.groups == groups;
  }
};

InferenceConvolution::InferenceConvolution() = default;
InferenceConvolution::~InferenceConvolution() = default;
InferenceConvolution::InferenceConvolution(InferenceConvolution&&) noexcept = default;
InferenceConvolution& InferenceConvolution::operator=(InferenceConvolution&&) noexcept = default;

bool InferenceConvolution::Accepts(const torch::Tensor& x, const torch::Tensor& weight) {
  const auto type = x.scalar_type();
  return !torch::GradMode::is_enabled() && x.device().is_cpu() && x.dim() == 4 && weight.dim() == 4 &&
         (type == torch::kFloat || type == torch::kBFloat16) && weight.scalar_type() == type &&
         x.is_contiguous(at::MemoryFormat::ChannelsLast);
}

std::string InferenceConvolution::Implementation() const {
  return plan_ && plan_->through_onednn ? plan_->implementation : "";
}

torch::Tensor ConvolutionThroughLibtorch(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                         const ConvolutionGeometry& g, Activation act, const torch::Tensor& residual) {
  torch::Tensor y = torch::conv2d(x, weight, bias, g.stride, g.padding, g.dilation, g.groups);
  if (residual.defined()) y = torch::GradMode::is_enabled() ? y + residual : y.add_(residual);
  return Activate(y, act);
}

torch::Tensor InferenceConvolution::Run(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                                        const ConvolutionGeometry& g, Activation act, const torch::Tensor& residual,
                                        bool weight_is_fixed) {
  // A residual of another shape broadcasts: libtorch's add does that.
  if (!Accepts(x, weight) || (residual.defined() && residual.sizes() != c10::IntArrayRef(OutputSizes(x, weight, g))))
    return ConvolutionThroughLibtorch(x, weight, bias, g, act, residual);
  if (!plan_ || !plan_->Matches(x, weight, bias, g, act, residual)) {
    auto plan = std::make_unique<Plan>();
    Plan& p = *plan;
    p.input_sizes = x.sizes().vec();
    p.weight_sizes = weight.sizes().vec();
    p.type = TypeOf(x);
    p.with_bias = bias.defined();
    p.with_residual = residual.defined();
    p.act = act;
    p.stride = g.stride;
    p.padding = g.padding;
    p.dilation = g.dilation;
    p.groups = g.groups;
    p.output_sizes = OutputSizes(x, weight, g);
    p.src = dnnl::memory::desc(SizesOf(x), p.type, Tag::nhwc);
    p.dst = dnnl::memory::desc(p.output_sizes, p.type, Tag::nhwc);
    if (p.with_bias) p.bias = dnnl::memory::desc({weight.size(0)}, TypeOf(bias), Tag::a);
    p.stored_weights = StoredWeights(weight, g.groups);
    const dnnl::convolution_forward::desc desc(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct, p.src, AnyLayout(p.stored_weights),
        p.bias, p.dst, {g.stride, g.stride}, {g.dilation - 1, g.dilation - 1}, {g.padding, g.padding},
        {g.padding, g.padding});
    // The residual add must come before the activation; where oneDNN has no
    // fast kernel with it, the add and the activation run after.
    for (const bool fuse_residual : {true, false}) {
      if (fuse_residual && !p.with_residual) continue;
      dnnl::post_ops ops;
      if (fuse_residual) ops.append_binary(dnnl::algorithm::binary_add, p.dst);
      if (fuse_residual || !p.with_residual) AppendActivation(ops, act);
      dnnl::primitive_attr attr;
      attr.set_post_ops(ops);
      try {
        const dnnl::convolution_forward::primitive_desc pd(desc, attr, Engine());
        p.implementation = pd.impl_info_str();
        if (IsReference(p.implementation)) continue;
        p.primitive = dnnl::convolution_forward(pd);
        p.packed_weights = dnnl::memory(pd.weights_desc(), Engine());
        p.pack = dnnl::reorder(dnnl::reorder::primitive_desc(Engine(), p.stored_weights, Engine(), pd.weights_desc()));
        p.fuses_residual = fuse_residual;
        p.through_onednn = true;
        break;
      } catch (const dnnl::error&) {
        // unsupported combination: try the next, or libtorch
      }
    }
    plan_ = std::move(plan);
  }
  Plan& p = *plan_;
  if (!p.through_onednn) return ConvolutionThroughLibtorch(x, weight, bias, g, act, residual);
  RECORD_FUNCTION("agronav::InferenceConvolution", std::vector<c10::IValue>({x}));

  const torch::Tensor w = weight.is_contiguous() || weight.is_contiguous(at::MemoryFormat::ChannelsLast)
                              ? weight
                              : weight.contiguous();
  if (!weight_is_fixed || p.packed_from != w.data_ptr() || p.packed_version != w._version()) {
    dnnl::memory stored(p.stored_weights, Engine(), w.data_ptr());
    p.pack.execute(Stream(), stored, p.packed_weights);
    p.packed_from = weight_is_fixed ? w.data_ptr() : nullptr;
    p.packed_version = weight_is_fixed ? w._version() : -1;
  }
  torch::Tensor y = torch::empty(p.output_sizes, x.options().memory_format(at::MemoryFormat::ChannelsLast));
  const torch::Tensor r = residual.defined() && p.fuses_residual
                              ? residual.to(x.scalar_type()).contiguous(at::MemoryFormat::ChannelsLast)
                              : torch::Tensor();
  const torch::Tensor b = bias.defined() ? bias.contiguous() : bias;
  std::unordered_map<int, dnnl::memory> args{
      {DNNL_ARG_SRC, dnnl::memory(p.src, Engine(), x.data_ptr())},
      {DNNL_ARG_WEIGHTS, p.packed_weights},
      {DNNL_ARG_DST, dnnl::memory(p.dst, Engine(), y.data_ptr())}};
  if (b.defined()) args.emplace(DNNL_ARG_BIAS, dnnl::memory(p.bias, Engine(), b.data_ptr()));
  if (r.defined()) args.emplace(DNNL_ARG_ATTR_MULTIPLE_POST_OP(0) | DNNL_ARG_SRC_1, dnnl::memory(p.dst, Engine(), r.data_ptr()));
  p.primitive.execute(Stream(), args);
  Stream().wait();
  if (p.with_residual && !p.fuses_residual) return Activate(y.add_(residual), act);
  return y;
}

}  // namespace agronav::nn

// int8 1x1 weights written straight into oneDNN's blocked layouts: byte for
// byte what oneDNN's own reorder writes, for the layouts its kernels choose.
#include "nn/packed_int8_weights.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstring>
#include <string>

#include "agronav/precision.hpp"

namespace agronav {
namespace {

using Tag = dnnl::memory::format_tag;
using DataType = dnnl::memory::data_type;

// The weights layout oneDNN picks for an int8 1x1 convolution at 45x80, as
// InferenceConvolution asks for it: `signed_input` s8 (else u8) source, an s8
// output, per-channel output scales, optionally a residual add (another
// kernel, another layout).
dnnl::memory::desc ChosenLayout(const dnnl::engine& engine, int64_t out, int64_t in, bool signed_input,
                                bool residual, std::string& implementation) {
  const dnnl::memory::dims src{1, in, 45, 80}, dst{1, out, 45, 80}, weights{out, in, 1, 1};
  const dnnl::memory::desc src_md(src, signed_input ? DataType::s8 : DataType::u8, Tag::nhwc);
  const dnnl::memory::desc dst_md(dst, DataType::s8, Tag::nhwc);
  const dnnl::memory::desc any_weights(weights, DataType::s8, Tag::any);
  const dnnl::memory::desc bias({out}, DataType::f32, Tag::a);
  const dnnl::convolution_forward::desc desc(dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct,
                                             src_md, any_weights, bias, dst_md, {1, 1}, {0, 0}, {0, 0}, {0, 0});
  dnnl::primitive_attr attr;
  attr.set_output_scales(1 << 1, std::vector<float>(out, 0.01f));
  if (residual) {
    dnnl::post_ops ops;
    ops.append_binary(dnnl::algorithm::binary_add, dst_md);
    attr.set_post_ops(ops);
  }
  const dnnl::convolution_forward::primitive_desc pd(desc, attr, engine);
  implementation = pd.impl_info_str();
  return pd.weights_desc();
}

// MobileNetV3-Small's squeeze-and-excitation projections and expansions
// (channel counts that do and do not fill the blocks), with a signed and an
// unsigned input, with and without a residual; weights over the whole int8
// range. On a route with AVX-512 VNNI every one of these layouts is taken.
TEST(PackedInt8Weights, WritesWhatOneDnnsReorderWrites) {
  // Without them int8 layers run as float (precision.hpp): nothing is packed.
  if (!CpuHasInt8DotProducts()) GTEST_SKIP() << "no int8 dot products (VNNI) on this route: int8 runs as float";
  const dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  dnnl::stream stream(engine);
  torch::manual_seed(41);
  int taken = 0, cases = 0;
  for (const auto& [out, in] : {std::pair<int64_t, int64_t>{16, 16}, {40, 96}, {96, 576}, {48, 120}, {240, 40},
                                {24, 88}, {128, 576}, {7, 5}})
    for (const bool signed_input : {true, false})
      for (const bool residual : {false, true}) {
        std::string implementation;
        const dnnl::memory::desc layout = ChosenLayout(engine, out, in, signed_input, residual, implementation);
        const std::string what = std::to_string(out) + "x" + std::to_string(in) + (signed_input ? " s8" : " u8") +
                                 (residual ? " + residual, " : ", ") + implementation;
        const nn::PackedInt8Weights packer(layout);
        ++cases;
        if (!packer.Taken()) continue;
        ++taken;
        const torch::Tensor q = torch::randint(-127, 128, {out, in, 1, 1}, torch::kChar);
        dnnl::memory plain({{out, in, 1, 1}, DataType::s8, Tag::abcd}, engine, q.data_ptr());
        dnnl::memory reordered(layout, engine);
        dnnl::reorder(plain, reordered).execute(stream, plain, reordered);
        stream.wait();
        std::vector<std::int8_t> written(layout.get_size(), 1);  // not zero: the padding must be written
        packer.Write(q.data_ptr<std::int8_t>(), written.data());
        // The blocks and, for a signed input, the int32 compensations after
        // them; oneDNN reserves space past those that its reorder leaves
        // unwritten and its kernels do not read.
        const int64_t padded_out = layout.data.padded_dims[0], blocks = padded_out * layout.data.padded_dims[1];
        const size_t compared = blocks + (signed_input ? sizeof(std::int32_t) * padded_out : 0);
        ASSERT_LE(compared, written.size()) << what;
        EXPECT_EQ(std::memcmp(written.data(), reordered.get_data_handle(), compared), 0) << what;
        if (signed_input) {  // the compensation is really there: -128 * the first row's sum
          const std::int32_t first = *reinterpret_cast<const std::int32_t*>(written.data() + blocks);
          EXPECT_EQ(first, -128 * q[0].sum().item<int64_t>()) << what;
        }
      }
  EXPECT_EQ(taken, cases);
}

// A layout it does not know (a 3x3 kernel's) is left to the reorder.
TEST(PackedInt8Weights, LeavesOtherLayoutsToTheReorder) {
  const dnnl::memory::desc three_by_three({16, 16, 3, 3}, DataType::s8, Tag::abcd);
  EXPECT_FALSE(nn::PackedInt8Weights(three_by_three).Taken());
  const dnnl::memory::desc float_weights({16, 16, 1, 1}, DataType::f32, Tag::abcd);
  EXPECT_FALSE(nn::PackedInt8Weights(float_weights).Taken());
}

}  // namespace
}  // namespace agronav

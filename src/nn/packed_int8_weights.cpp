#include "nn/packed_int8_weights.hpp"

#include <cstring>

namespace agronav::nn {
namespace {

// The offsets of index x of dimension `dim` in a blocked layout: the outer
// block's stride, and the place within the inner blocks (innermost last).
// A blocked offset is the sum of such terms over the dimensions.
std::vector<int64_t> DimensionOffsets(const dnnl_blocking_desc_t& b, int dim, int64_t padded) {
  std::vector<int64_t> offsets(padded);
  int64_t block = 1;
  for (int k = 0; k < b.inner_nblks; ++k)
    if (b.inner_idxs[k] == dim) block *= b.inner_blks[k];
  for (int64_t x = 0; x < padded; ++x) {
    int64_t offset = x / block * b.strides[dim], step = 1, divisor = 1;
    for (int k = b.inner_nblks - 1; k >= 0; --k) {
      if (b.inner_idxs[k] == dim) {
        offset += (x / divisor) % b.inner_blks[k] * step;
        divisor *= b.inner_blks[k];
      }
      step *= b.inner_blks[k];
    }
    offsets[x] = offset;
  }
  return offsets;
}

}  // namespace

PackedInt8Weights::PackedInt8Weights(const dnnl::memory::desc& layout) {
  const dnnl_memory_desc_t& d = layout.data;
  const auto flags = d.extra.flags;
  const bool compensation = flags & dnnl_memory_extra_flag_compensation_conv_s8s8;
  const bool known_flags =
      (flags & ~(dnnl_memory_extra_flag_compensation_conv_s8s8 | dnnl_memory_extra_flag_scale_adjust)) == 0 &&
      (!(flags & dnnl_memory_extra_flag_scale_adjust) || d.extra.scale_adjust == 1.0f) &&
      (!compensation || d.extra.compensation_mask == 1);
  if (d.ndims != 4 || d.data_type != dnnl_s8 || d.format_kind != dnnl_blocked || d.offset0 != 0 || !known_flags ||
      d.dims[2] != 1 || d.dims[3] != 1 || d.padded_dims[2] != 1 || d.padded_dims[3] != 1)
    return;
  for (int i = 0; i < 4; ++i)
    if (d.padded_offsets[i] != 0) return;
  out_channels_ = d.dims[0];
  in_channels_ = d.dims[1];
  padded_out_ = d.padded_dims[0];
  weight_bytes_ = static_cast<size_t>(d.padded_dims[0] * d.padded_dims[1]);
  compensation_ = compensation;
  total_bytes_ = layout.get_size();
  // The blocks, then the compensation (oneDNN reserves more after it, left
  // zero); else the layout is not the one described above.
  if (total_bytes_ < weight_bytes_ + (compensation_ ? sizeof(std::int32_t) * padded_out_ : 0)) return;
  out_offset_ = DimensionOffsets(d.format_desc.blocking, 0, out_channels_);
  in_offset_ = DimensionOffsets(d.format_desc.blocking, 1, in_channels_);
  fours_ = in_channels_ % 4 == 0;
  for (int64_t i = 0; i < in_channels_ && fours_; ++i)
    fours_ = i % 4 == 0 || in_offset_[i] == in_offset_[i - 1] + 1;
  taken_ = true;
}

void PackedInt8Weights::Write(const std::int8_t* q, void* out) const {
  auto* bytes = static_cast<std::int8_t*>(out);
  std::memset(bytes, 0, total_bytes_);
  std::int32_t* compensation = compensation_ ? reinterpret_cast<std::int32_t*>(bytes + weight_bytes_) : nullptr;
  for (int64_t o = 0; o < out_channels_; ++o) {
    const std::int8_t* row = q + o * in_channels_;
    std::int8_t* to = bytes + out_offset_[o];
    if (fours_) {
      for (int64_t i = 0; i < in_channels_; i += 4) std::memcpy(to + in_offset_[i], row + i, 4);
    } else {
      for (int64_t i = 0; i < in_channels_; ++i) to[in_offset_[i]] = row[i];
    }
    if (!compensation) continue;
    std::int32_t sum = 0;
    for (int64_t i = 0; i < in_channels_; ++i) sum += row[i];
    compensation[o] = -128 * sum;
  }
}

}  // namespace agronav::nn

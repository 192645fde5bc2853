// Internal: int8 weights of a 1x1 convolution written straight into the
// blocked layout that oneDNN's kernel chose, with the correction an int8
// (signed) input needs. Squeeze and excitation give the projection after
// them new weights on every frame; oneDNN's reorder into that layout took
// 15-46 us a layer (about 0.25 ms a frame for MobileNetV3-Small's nine).
#pragma once

#include <dnnl.hpp>

#include <cstdint>
#include <vector>

namespace agronav::nn {

class PackedInt8Weights {
 public:
  // For `layout`, the weights descriptor of a primitive (groups 1, 1x1,
  // int8). Taken() is false for a layout this does not know: then the
  // caller reorders.
  explicit PackedInt8Weights(const dnnl::memory::desc& layout);
  bool Taken() const { return taken_; }

  // Writes q (int8 [O][I], row-major) into `out` (layout.get_size() bytes):
  // the blocks, zero where the layout pads O or I, then for a signed input
  // each output channel's -128 * sum of its weights (int32), as oneDNN's
  // reorder writes them.
  void Write(const std::int8_t* q, void* out) const;

 private:
  bool taken_ = false;
  int64_t out_channels_ = 0, in_channels_ = 0, padded_out_ = 0;
  size_t weight_bytes_ = 0, total_bytes_ = 0;
  bool compensation_ = false;
  std::vector<int64_t> out_offset_, in_offset_;  // a weight's place: out_offset_[o] + in_offset_[i]
  // Where the inputs of a block of 4 lie side by side in every block (the
  // VNNI layouts, 4 inputs to a 32-bit lane): one 4-byte copy each.
  bool fours_ = false;
};

}  // namespace agronav::nn

// Internal: the class index of every pixel of resized logits, without the
// resized logits. At 640x360, libtorch's resize of the LR-ASPP head's
// 8-channel logits from 1/2 scale and its argmax over them take 5-6 ms a
// frame on 2 threads (a 7 MB map written and read back); this pass resizes
// one row at a time in cache and keeps only the index.
#pragma once

#include <array>
#include <vector>

#include <torch/torch.h>

#include "nn/kernel_route.hpp"

namespace agronav::nn {

// logits: [N, K, h, w], float32 or bfloat16, any layout, K <= 255. `sizes`:
// the resizes in turn, {height, width} each, as Resize (libtorch's bilinear,
// align_corners = false) would make them: {input size, frame size} is the
// segmenter's test-time chain. Returns uint8 [N, H, W] at the last size: the
// index of the largest resized logit, the first of equal ones. The resizes
// are composed into one set of weights per axis, so that the result differs
// from Resize then argmax only where two logits tie within float32 rounding.
torch::Tensor ArgmaxOfResized(const torch::Tensor& logits, const std::vector<std::array<int64_t, 2>>& sizes,
                              KernelRoute route = FastestRoute());

}  // namespace agronav::nn

// Internal: the class index of every pixel of resized logits, without the
// resized logits. At 640x360, libtorch's resize of the LR-ASPP head's
// 8-channel logits from 1/2 scale and its argmax over them take 5-6 ms a
// frame on 2 threads (a 7 MB map written and read back); this pass resizes
// one row at a time in cache and keeps only the index. The same for linear
// colour models evaluated at the resized pixels (the refined labels).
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

// models: [N, 4 M, h, w], M linear colour models of 4 planes each (a for the
// colour's 3 channels, then b), resized as ArgmaxOfResized resizes; colour:
// uint8 [N, H, W, 3] at the last size, its channels in the models' order.
// Each pixel's models are evaluated with its colour c (scaled to [0, 1]): d_m
// = a_m . c + b_m. Returns uint8 [N, H, W]: 0 where no d_m is above 0, else 1
// + the first m of the largest d_m. With the guided fits of the differences
// of class scores from one class (GuidedFilter::FitMeans), the class of the
// largest filtered score at the larger image's pixels.
torch::Tensor ArgmaxOfResizedLinearModels(const torch::Tensor& models, const torch::Tensor& colour,
                                          const std::vector<std::array<int64_t, 2>>& sizes,
                                          KernelRoute route = FastestRoute());

}  // namespace agronav::nn

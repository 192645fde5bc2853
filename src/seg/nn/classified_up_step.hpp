// Internal: the LR-ASPP head's last up-step and its classifier as one pass,
// for inference. At 1/2 of a 640x360 frame the steps one by one write a
// 128-channel map of 57600 pixels (15 MB in float32, half in bfloat16), add
// the resized coarse map into it, read it back for the classifier and write
// the logits: about 4 ms a frame on 2 threads. Here each pixel's 128 values
// live in registers between the skip convolution and the classifier.
#pragma once

#include "kernel_loop.hpp"

#include <torch/torch.h>

namespace agronav::nn {

// logits = classifier(relu(skip_conv(skip) + resize(coarse))), the resize
// libtorch's bilinear one (align_corners = false) to skip's size.
// skip: [N, S, H, W], float32, bfloat16 or an int8 map (quantized_map.hpp);
// skip_weight: [C, S, 1, 1], no bias; coarse: [N, C, h, w], float32 or
// bfloat16 (the step's part on the coarse map, bias included);
// classifier_weight: [K, C, 1, 1]; classifier_bias: [K]. Weights of any
// floating type. Computed in float32 on the inputs' values; returns float32
// logits [N, K, H, W], channels-last.
torch::Tensor ClassifiedUpStep(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse,
                               const torch::Tensor& classifier_weight, const torch::Tensor& classifier_bias,
                               KernelLoop loop = KernelLoop::kFastest);

}  // namespace agronav::nn

// Internal: the LR-ASPP head's last up-step and its classifier as one pass,
// for inference. At 1/2 of a 640x360 frame the steps one by one write a
// 128-channel map of 57600 pixels (15 MB in float32, half in bfloat16), add
// the resized coarse map into it, read it back for the classifier and write
// the logits: about 4 ms a frame on 2 threads. Here each pixel's 128 values
// live in registers between the skip convolution and the classifier.
#pragma once

#include "nn/kernel_route.hpp"

#include <torch/torch.h>

namespace agronav::nn {

// logits = classifier(relu(skip_conv(skip) + resize(coarse))), the resize
// libtorch's bilinear one (align_corners = false) to skip's size.
// skip: [N, S, H, W], float32, bfloat16 or an int8 map (quantized_map.hpp);
// skip_weight: [C, S, 1, 1], no bias; coarse: [N, C, h, w], float32 or
// bfloat16 (the step's part on the coarse map, bias included);
// classifier_weight: [K, C, 1, 1]; classifier_bias: [K]. Weights of any
// floating type. Returns float32 logits [N, K, H, W], channels-last.
// Computed in float32 on the inputs' values, except where
// ClassifiedUpStepTakesBFloat16: then the products are bfloat16 ones (the
// weights and the ReLU's output rounded to bfloat16, as in the steps one by
// one of a bf16 network), the sums float32.
torch::Tensor ClassifiedUpStep(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse,
                               const torch::Tensor& classifier_weight, const torch::Tensor& classifier_bias,
                               KernelRoute route = FastestRoute());

// Whether neither map is float32 (skip bfloat16 or int8, coarse bfloat16: a
// bf16 or int8 network), the CPU has bfloat16 dot products, the loop is the
// fastest and C is a multiple of 32 up to 128 and K at most 16.
bool ClassifiedUpStepTakesBFloat16(const torch::Tensor& skip, const torch::Tensor& coarse, int64_t classes,
                                   KernelRoute route = FastestRoute());

// The up-steps before the last, likewise without a classifier: relu(
// skip_conv(skip) + resize(coarse)) as a map [N, C, H, W], channels-last,
// with bfloat16 products: a bfloat16 map (the ReLU's output rounded once),
// or where output_scale > 0 an int8 map (kQUInt8) of that scale, rounded
// from the float32 sums (for an int8 convolution after it: the head's 1/4
// scale map is 1.8 MB in bfloat16 at 640x360).
// Only where RefinedUpStepTakes (a bf16 or int8 network's maps on a CPU with
// bfloat16 dot products, C a multiple of 32 up to 128); elsewhere the steps
// run one by one (InferenceConvolution, AddResizedInPlace).
bool RefinedUpStepTakes(const torch::Tensor& skip, const torch::Tensor& coarse);
torch::Tensor RefinedUpStep(const torch::Tensor& skip, const torch::Tensor& skip_weight, const torch::Tensor& coarse,
                            float output_scale = 0);

}  // namespace agronav::nn

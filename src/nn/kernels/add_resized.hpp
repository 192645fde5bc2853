// Internal: y += bilinear_resize(coarse, size of y), in place, for inference
// on channels-last maps: the LR-ASPP head's up-steps at inference before the
// last one (see lraspp.hpp; the last is ClassifiedUpStep). One pass over y,
// where a resize and an add would write a map of y's size (at 1/4 of a
// 640x360 frame: 3.7 MB freshly allocated per frame) and read it back.
#pragma once

#include "nn/activation.hpp"
#include "nn/kernel_route.hpp"

#include <torch/torch.h>

namespace agronav::nn {

// y: [N, C, H, W], coarse: [N, C, h, w], both channels-last and of one type,
// float32 or bfloat16. The resize is libtorch's bilinear one with
// align_corners = false, computed in float32; act(y + resized) is rounded
// once (ReLU in the same pass, other activations after it). Returns y.
torch::Tensor& AddResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse, Activation act = Activation::kNone,
                                 KernelRoute route = FastestRoute());

// y *= bilinear_resize(coarse, size of y), likewise: the LR-ASPP head's
// ASPP branch times its resized image-pooling branch (a 1x2 map at 1/8 of a
// 640x360 frame), without the resized map (libtorch: 0.25 ms of resize and
// multiply a frame).
torch::Tensor& MultiplyResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse,
                                      KernelRoute route = FastestRoute());

}  // namespace agronav::nn

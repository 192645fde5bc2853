// Internal: y += bilinear_resize(coarse, size of y), in place, for inference
// on channels-last maps: the up-steps of the LR-ASPP head at inference (see
// lraspp.hpp). One pass over y, where a resize and an add would write a map
// of y's size (at 1/2 of a 640x360 frame: 15 MB freshly allocated per frame)
// and read it back.
#pragma once

#include <torch/torch.h>

namespace agronav::nn {

// y: [N, C, H, W], coarse: [N, C, h, w], both channels-last and of one type,
// float32 or bfloat16. The resize is libtorch's bilinear one with
// align_corners = false, computed in float32; y + resized is rounded once.
// Returns y.
torch::Tensor& AddResizedInPlace(torch::Tensor& y, const torch::Tensor& coarse);

}  // namespace agronav::nn

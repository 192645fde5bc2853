// Internal: the shape of a depthwise convolution as depthwise_nhwc.cpp's row
// loops read it (the portable one and x86/depthwise_nhwc_avx512.cpp).
#pragma once

#include <cstdint>

#include "nn/activation.hpp"

namespace agronav::nn {

// Input h x w x c (NHWC), kernel kh x kw, output ho x wo.
struct DepthwiseGeometry {
  int64_t h, w, c, kh, kw, ho, wo, stride, padding, dilation;
  Activation act;  // on the float32 sums, before any rounding
};

}  // namespace agronav::nn

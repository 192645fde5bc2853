// Internal: argmax_of_resized.cpp's resize taps along one axis as its row
// loops read them (the portable loop and x86/argmax_of_resized_avx512.cpp).
#pragma once

#include <cstdint>
#include <vector>

namespace agronav::nn {

// `taps` per output (the most any output has), tap-major: source[t * size +
// o], weight[t * size + o]; the missing ones weigh 0. For the AVX-512 loop,
// per block of 16 outputs: where all their sources (of weight > 0) lie
// within 16 samples from window[block], their offsets from it in local[t *
// size + o] (0 for the missing taps); else window -1.
struct PaddedTaps {
  int64_t size = 0, taps = 0;
  std::vector<int32_t> source;
  std::vector<float> weight;
  std::vector<int32_t> window, local;
};

}  // namespace agronav::nn

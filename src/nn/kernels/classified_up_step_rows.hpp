// Internal: classified_up_step.cpp's weights and row loops as its plain loop
// and its AVX-512 ones (x86/classified_up_step_avx512.cpp) take them.
#pragma once

#include <cstdint>
#include <vector>

#include "nn/kernels/bilinear_taps.hpp"

namespace agronav::nn {

// The weights as the loops read them (S skip inputs, C channels, K classes).
struct StepWeights {
  int64_t inputs = 0, channels = 0, classes = 0;
  std::vector<float> skip;        // [S][C]: input k's weight for each channel, times an int8 skip's scale
  std::vector<float> classifier;  // [K rounded up to 8 or 16][C], the rows past K zero
  std::vector<float> bias;        // as many, the same padding
  std::vector<float> classifier_by_channel;  // the classifier transposed, [C][K rounded up]: the plain loop's
  // For bfloat16 products only: S rounded up to even; the skip weights of
  // inputs 2i and 2i + 1 side by side, [S / 2][C][2]; the classifier's.
  int64_t paired_inputs = 0;
  std::vector<std::uint16_t> skip_pairs, classifier_bfloat16;
  float output_inverse_scale = 0;  // RefinedUpStep's int8 output: 1 / its scale
};

// One output row: `width` pixels of `skip`, `blended` (the coarse map's two
// source rows blended for this row, C float32 values per coarse pixel), `taps`
// along the width; writes K logits per pixel. Float32 products take S float32
// values per pixel, bfloat16 ones S rounded up to even bfloat16 values.
template <class T, class O = float>
using RowFunction = void (*)(const T* skip, const float* blended, const BilinearTap* taps, int64_t width,
                             const StepWeights& w, O* out);

// Which loop a call runs: one of them is set (the refines both, the output's
// type picks). `refine`: no classifier, the ReLU's output stored as bfloat16;
// `refine_int8`: as the integers of an int8 map (RefinedUpStep).
struct RowLoop {
  RowFunction<float> float32 = nullptr;
  RowFunction<std::uint16_t> bfloat16 = nullptr;
  RowFunction<std::uint16_t, std::uint16_t> refine = nullptr;
  RowFunction<std::uint16_t, std::uint8_t> refine_int8 = nullptr;
};

}  // namespace agronav::nn

// Models that leave the project: `agronav export`. A fused model as a
// TorchScript module that libtorch and Python's torch.jit.load run without
// agronav:
//
//   m = torch.jit.load("nav.pt")
//   seg_logits, hough_logits = m(rgb)   # rgb: [1, 3, H, W] float RGB in [0, 1]
//
// The module resizes the image to the model's input (bilinear; an image of
// that size passes unchanged), normalizes it as agronav does and returns the
// network's outputs: class logits [1, 8, h/2, w/2] (the adaptation classes,
// h x w the model's input) and Hough logits [1, kinds, numangle, numrho]
// (kinds in the model card's order: row, boundary). Decoding (sigmoid,
// threshold, peaks, the vanishing point) stays agronav's.
#pragma once

#include <string>

namespace agronav {

// Throws InputError (the model) or Error (the output cannot be written).
void ExportTorchScript(const std::string& fused_model_path, const std::string& output_path);

}  // namespace agronav

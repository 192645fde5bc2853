// Two fused models of one architecture blended weight by weight:
// (1 - share) base + share tuned. A model fine-tuned from a base and blended
// back with it keeps much of both (weight-space ensembles: Wortsman et al.,
// "Robust fine-tuning of zero-shot models", CVPR 2022): the fields a
// fine-tuning stage adds, without all it costs on the ones the base knew.
//
//   agronav train blend --base models/nav.agronav --tuned runs/x/last.agronav --share 0.5 -o blended.agronav
#pragma once

#include <string>

namespace agronav {

// Writes the blend to output_path. Throws ConfigError where share is
// outside [0, 1] or the models differ (architecture, classes, Hough bins,
// input, default line kind: named), InputError for a model file that cannot
// be read.
void BlendFusedModels(const std::string& base_path, const std::string& tuned_path, double share,
                      const std::string& output_path);

}  // namespace agronav

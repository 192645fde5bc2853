#include "agronav/tools/fused_blend.hpp"

#include <stdexcept>

#include "agronav/error.hpp"
#include "models/fused/fused_model_file.hpp"
#include "nn/layers.hpp"

namespace agronav {
namespace {

// The first property in which the two models differ, or empty.
std::string Difference(const FusedModelInfo& a, const FusedModelInfo& b) {
  if (a.architecture != b.architecture) return "architecture " + a.architecture + " against " + b.architecture;
  if (a.classes != b.classes || a.num_classes != b.num_classes) return "class set";
  if (a.numangle != b.numangle || a.numrho != b.numrho) return "Hough bins";
  if (a.input.width != b.input.width || a.input.height != b.input.height) return "input size";
  if (a.default_line_kind != b.default_line_kind)
    return "default line kind " + a.default_line_kind + " against " + b.default_line_kind;
  return {};
}

}  // namespace

void BlendFusedModels(const std::string& base_path, const std::string& tuned_path, double share,
                      const std::string& output_path) {
  if (!(share >= 0 && share <= 1)) throw ConfigError("blend share = " + std::to_string(share) + ": must be in [0, 1]");
  FusedModelFile base = LoadFusedModel(base_path);
  const FusedModelFile tuned = LoadFusedModel(tuned_path);
  if (const std::string d = Difference(base.info, tuned.info); !d.empty())
    throw ConfigError(base_path + " and " + tuned_path + " cannot be blended: their " + d + " differ");
  try {
    nn::BlendWeightsInto(*tuned.network, share, *base.network);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(base_path + " and " + tuned_path + " cannot be blended: " + e.what());
  }
  SaveFusedModel(base, output_path);
}

}  // namespace agronav

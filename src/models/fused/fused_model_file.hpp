// Internal: the fused model file, a model archive (core/model_archive.hpp)
// of kind "fused" with architecture, class set, bins, input size and the
// default line kind.
#pragma once

#include <string>

#include "agronav/fused_model.hpp"
#include "models/fused/nn/fused_network.hpp"

namespace agronav {

struct FusedModelFile {
  FusedModelInfo info;
  nn::FusedNetwork network{nullptr};
};

// A new network for info (the reference initialization); throws ConfigError.
FusedModelFile MakeFusedModel(const FusedModelInfo& info);
void SaveFusedModel(const FusedModelFile& model, const std::string& path);
// Throws InputError naming the file and the problem.
FusedModelFile LoadFusedModel(const std::string& path);

// The index of a line kind among FusedLineKindNames(); throws ConfigError.
int FusedLineKindIndex(const std::string& kind);

}  // namespace agronav

#include "models/fused/fused_model_file.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "nn/model_archive.hpp"

namespace agronav {
namespace {
constexpr const char* kKind = "fused";

void Check(const FusedModelInfo& info) {
  if (info.input.width < 64 || info.input.height < 64) throw ConfigError("fused network input must be at least 64x64");
  if (info.input.width % 8 != 0 || info.input.height % 8 != 0)
    throw ConfigError(fmt::format("fused network input {}x{}: sides must be multiples of 8", info.input.width,
                                  info.input.height));
  FusedLineKindIndex(info.default_line_kind);
}
}  // namespace

const std::vector<std::string>& FusedLineKindNames() { return nn::FusedLineKinds(); }

int FusedLineKindIndex(const std::string& kind) {
  const auto& kinds = FusedLineKindNames();
  const auto it = std::find(kinds.begin(), kinds.end(), kind);
  if (it == kinds.end())
    throw ConfigError(fmt::format("line kind '{}': the fused model has {}", kind, fmt::join(kinds, ", ")));
  return static_cast<int>(it - kinds.begin());
}

FusedModelFile MakeFusedModel(const FusedModelInfo& info) {
  Check(info);
  FusedModelFile model{info, nn::FusedNetwork(nn::FusedNetworkOptions{info.architecture, info.num_classes,
                                                                       info.numangle, info.numrho})};
  model.info.parameters = 0;
  for (const auto& p : model.network->parameters()) model.info.parameters += p.numel();
  return model;
}

void SaveFusedModel(const FusedModelFile& model, const std::string& path) {
  ModelArchiveWriter archive(kKind);
  archive.Put("architecture", model.info.architecture);
  archive.Put("class_set", ToString(model.info.classes));
  archive.Put("num_classes", static_cast<int64_t>(model.info.num_classes));
  archive.Put("numangle", static_cast<int64_t>(model.info.numangle));
  archive.Put("numrho", static_cast<int64_t>(model.info.numrho));
  archive.Put("input_width", static_cast<int64_t>(model.info.input.width));
  archive.Put("input_height", static_cast<int64_t>(model.info.input.height));
  archive.Put("default_line_kind", model.info.default_line_kind);
  archive.PutWeights(*model.network);
  archive.Save(path);
}

FusedModelFile LoadFusedModel(const std::string& path) {
  ModelArchiveReader archive(path, kKind);
  FusedModelInfo info;
  info.architecture = archive.String("architecture");
  info.num_classes = static_cast<int>(archive.Int("num_classes"));
  info.numangle = static_cast<int>(archive.Int("numangle"));
  info.numrho = static_cast<int>(archive.Int("numrho"));
  info.input = {static_cast<int>(archive.Int("input_width")), static_cast<int>(archive.Int("input_height"))};
  info.default_line_kind = archive.String("default_line_kind");
  FusedModelFile model;
  try {
    info.classes = ParseClassSet(archive.String("class_set"));
    if (info.num_classes != static_cast<int>(Classes(info.classes).size()))
      throw ConfigError(fmt::format("{} classes for class set {}", info.num_classes, ToString(info.classes)));
    model = MakeFusedModel(info);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  model.info.path = path;
  archive.LoadWeights(*model.network);
  return model;
}

}  // namespace agronav

#include <algorithm>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/fused_training.hpp"
#include "core/yaml_section.hpp"

namespace agronav {

void FusedTrainConfig::Validate() const {
  auto fail = [](const std::string& field, const std::string& rule) { throw ConfigError(field + " " + rule); };
  auto probability = [&](const std::string& field, double p) {
    if (!(p >= 0 && p <= 1)) fail(field, "must be in [0, 1]");
  };
  if (numangle < 4 || numrho < 16) fail("numangle / numrho", "must be >= 4 / >= 16");
  if (input.width < 64 || input.height < 64 || input.width % 8 || input.height % 8)
    fail("input_size", "must be at least 64x64, sides multiples of 8");
  if (default_line_kind != "row" && default_line_kind != "boundary") fail("default_line_kind", "must be row or boundary");
  if (sources.empty()) fail("sources", "must list at least one data set");
  for (const FusedTrainSource& s : sources) {
    if (!(s.weight > 0)) fail("sources.weight", "must be > 0 (" + s.dataset + ")");
    if (!s.pseudo_labels.empty() && s.pseudo_labels != "excess-green")
      fail("sources.pseudo_labels", "must be excess-green or empty (" + s.dataset + ")");
  }
  const auto& classes = Classes(ClassSet::kAdaptation);
  for (const auto& [name, weight] : class_weights) {
    const std::string& class_name = name;  // C++17 lambdas cannot capture a structured binding
    if (std::none_of(classes.begin(), classes.end(), [&](const ClassInfo& c) { return c.name == class_name; }))
      fail("class_weights." + name, "is not an adaptation class (soil, vegetation, sky, human, vehicle, building, fence, other)");
    if (!(weight > 0)) fail("class_weights." + name, "must be > 0");
  }
  if (validation_lines.empty() && validation_seg.empty() && validation_hazards.empty())
    fail("validation", "must list at least one line or segmentation set (held-out data picks the best model)");
  if (iterations < 1) fail("iterations", "must be >= 1");
  if (batch_size < 1) fail("batch_size", "must be >= 1");
  if (!(lr > 0)) fail("lr", "must be > 0");
  if (!(min_lr >= 0 && min_lr <= lr)) fail("min_lr", "must be in [0, lr]");
  if (weight_decay < 0) fail("weight_decay", "must be >= 0");
  if (warmup < 0) fail("warmup", "must be >= 0");
  if (!(poly_power > 0)) fail("poly_power", "must be > 0");
  if (!(line_loss_weight >= 0)) fail("line_loss_weight", "must be >= 0");
  if (!(weight_average >= 0 && weight_average < 1)) fail("weight_average", "must be in [0, 1) (0: no average)");
  probability("augment.crop_probability", crop_probability);
  if (!(crop_min_scale > 0.1 && crop_min_scale <= 1)) fail("augment.crop_min_scale", "must be in (0.1, 1]");
  probability("augment.low_resolution_probability", low_resolution_probability);
  probability("augment.blur_probability", blur_probability);
  probability("augment.jpeg_probability", jpeg_probability);
  if (max_side < 64) fail("max_side", "must be >= 64");
  if (!(threshold > 0 && threshold < 1)) fail("threshold", "must be in (0, 1)");
  if (validate_every < 1 || checkpoint_every < 1) fail("validate_every / checkpoint_every", "must be >= 1");
  if (output_dir.empty()) fail("output_dir", "must be set");
}

void FusedTrainConfig::LeaveOut(const std::vector<std::string>& kinds) {
  for (const std::string& kind : kinds) {
    const auto of_kind = [&](const FusedTrainSource& s) { return ParseDatasetSpec(s.dataset).kind == kind; };
    const auto removed = std::remove_if(sources.begin(), sources.end(), of_kind);
    if (removed == sources.end()) throw ConfigError("leave out " + kind + ": no training source is a " + kind + " set");
    sources.erase(removed, sources.end());
  }
  if (sources.empty()) throw ConfigError("leave out: no training source would remain");
}

FusedTrainConfig LoadFusedTrainConfig(const std::string& path) {
  FusedTrainConfig c;
  Section top(LoadYamlFile(path), path, "");
  top.Read("architecture", c.architecture);
  top.Read("numangle", c.numangle);
  top.Read("numrho", c.numrho);
  top.ReadPair("input_size", c.input.height, c.input.width, "[height, width]");
  top.Read("default_line_kind", c.default_line_kind);
  top.Read("init_from", c.init_from);
  for (Section& source_section : top.Items("sources")) {
    FusedTrainSource source;
    source_section.Read("dataset", source.dataset);
    source_section.Read("weight", source.weight);
    source_section.Read("pseudo_labels", source.pseudo_labels);
    source_section.RejectUnknown();
    if (source.dataset.empty()) source_section.Fail("dataset", "must be set (KIND:PATH[:SPLIT])");
    c.sources.push_back(source);
  }
  Section validation = top.Child("validation");
  validation.Read("lines", c.validation_lines);
  validation.Read("seg", c.validation_seg);
  validation.Read("hazards", c.validation_hazards);
  validation.RejectUnknown();
  top.Read("iterations", c.iterations);
  top.Read("batch_size", c.batch_size);
  Section optimizer = top.Child("optimizer");
  optimizer.Read("lr", c.lr);
  optimizer.Read("weight_decay", c.weight_decay);
  optimizer.Read("warmup", c.warmup);
  optimizer.Read("poly_power", c.poly_power);
  optimizer.Read("min_lr", c.min_lr);
  optimizer.RejectUnknown();
  top.Read("line_loss_weight", c.line_loss_weight);
  top.Read("class_weights", c.class_weights);
  top.Read("weight_average", c.weight_average);
  Section augment = top.Child("augment");
  augment.Read("crop_probability", c.crop_probability);
  augment.Read("crop_min_scale", c.crop_min_scale);
  augment.Read("flip", c.flip);
  augment.Read("photometric", c.photometric);
  augment.Read("low_resolution_probability", c.low_resolution_probability);
  augment.Read("blur_probability", c.blur_probability);
  augment.Read("jpeg_probability", c.jpeg_probability);
  augment.RejectUnknown();
  top.Read("max_side", c.max_side);
  top.Read("threshold", c.threshold);
  top.Read("validate_every", c.validate_every);
  top.Read("checkpoint_every", c.checkpoint_every);
  top.Read("seed", c.seed);
  top.Read("output_dir", c.output_dir);
  top.RejectUnknown();
  try {
    c.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return c;
}

}  // namespace agronav

#include "agronav/error.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/tools/seg_training.hpp"
#include "core/yaml_section.hpp"

namespace agronav {

void SegTrainConfig::Validate() const {
  auto fail = [](const std::string& field, const std::string& rule) { throw ConfigError(field + " " + rule); };
  if (stages.empty()) fail("stages", "must list at least one stage");
  for (size_t i = 0; i < stages.size(); ++i) {
    const std::string name = "stages[" + std::to_string(i) + "]";
    if (stages[i].sources.empty()) fail(name + ".sources", "must list at least one data set");
    if (stages[i].iterations < 1) fail(name + ".iterations", "must be >= 1");
    if (!(stages[i].lr > 0)) fail(name + ".lr", "must be > 0");
    for (const SegTrainSource& s : stages[i].sources)
      if (!(s.weight > 0)) fail(name + ".sources.weight", "must be > 0");
  }
  if (batch_size < 1) fail("batch_size", "must be >= 1");
  if (crop_height < 16 || crop_width < 16) fail("crop", "must be at least 16x16");
  if (!(scale_min > 0 && scale_min <= scale_max)) fail("scale", "must be [min, max] with 0 < min <= max");
  if (!(cat_max_ratio > 0 && cat_max_ratio <= 1)) fail("cat_max_ratio", "must be in (0, 1]");
  if (!(momentum >= 0 && momentum < 1)) fail("optimizer.momentum", "must be in [0, 1)");
  if (weight_decay < 0) fail("optimizer.weight_decay", "must be >= 0");
  if (min_lr < 0) fail("optimizer.min_lr", "must be >= 0");
  if (!class_weights.empty() && static_cast<int>(class_weights.size()) != static_cast<int>(Classes(classes).size()))
    fail("class_weights", "must have one weight per class (" + std::to_string(Classes(classes).size()) + ")");
  if (validate_every < 1 || checkpoint_every < 1) fail("validate_every / checkpoint_every", "must be >= 1");
  if (validation_width < 32) fail("validation_width", "must be >= 32");
  if (output_dir.empty()) fail("output_dir", "must be set");
}

SegTrainConfig LoadSegTrainConfig(const std::string& path) {
  SegTrainConfig c;
  Section top(LoadYamlFile(path), path, "");
  top.Read("architecture", c.architecture);
  std::string classes = ToString(c.classes);
  top.Read("classes", classes);
  for (Section& stage_section : top.Items("stages")) {
    SegTrainStage stage;
    stage_section.Read("name", stage.name);
    stage_section.Read("iterations", stage.iterations);
    stage_section.Read("lr", stage.lr);
    for (Section& source_section : stage_section.Items("sources")) {
      SegTrainSource source;
      source_section.Read("dataset", source.dataset);
      source_section.Read("weight", source.weight);
      if (source.dataset.empty()) source_section.Fail("dataset", "is required (KIND:PATH[:SPLIT])");
      source_section.RejectUnknown();
      stage.sources.push_back(source);
    }
    stage_section.RejectUnknown();
    c.stages.push_back(stage);
  }
  top.Read("validation", c.validation);
  top.Read("batch_size", c.batch_size);
  top.ReadPair("crop", c.crop_height, c.crop_width, "[height, width]");
  top.Read("base_short_side", c.base_short_side);
  top.ReadPair("scale", c.scale_min, c.scale_max, "[min, max]");
  top.Read("cat_max_ratio", c.cat_max_ratio);
  top.Read("flip", c.flip);
  top.Read("photometric", c.photometric);
  Section optimizer = top.Child("optimizer");
  optimizer.Read("momentum", c.momentum);
  optimizer.Read("weight_decay", c.weight_decay);
  optimizer.Read("poly_power", c.poly_power);
  optimizer.Read("min_lr", c.min_lr);
  optimizer.RejectUnknown();
  top.Read("class_weights", c.class_weights);
  top.Read("validate_every", c.validate_every);
  top.Read("checkpoint_every", c.checkpoint_every);
  top.Read("validation_width", c.validation_width);
  top.Read("seed", c.seed);
  top.Read("output_dir", c.output_dir);
  top.RejectUnknown();
  try {
    c.classes = ParseClassSet(classes);
    c.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return c;
}

}  // namespace agronav

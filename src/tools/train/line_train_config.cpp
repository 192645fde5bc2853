#include "agronav/error.hpp"
#include "agronav/tools/line_training.hpp"
#include "core/yaml_section.hpp"

namespace agronav {

void LineTrainConfig::Validate() const {
  auto fail = [](const std::string& field, const std::string& rule) { throw ConfigError(field + " " + rule); };
  if (numangle < 4 || numrho < 8) fail("numangle / numrho", "must be >= 4 / >= 8");
  if (input.width < 32 || input.height < 32) fail("input_size", "must be at least 32x32");
  if (input_kind != "raw" && input_kind != "overlay") fail("input", "must be raw or overlay");
  if (overlay_method != "classical" && overlay_method != "learned" && overlay_method != "labels")
    fail("overlay.method", "must be classical, learned or labels");
  if (input_kind == "overlay" && overlay_method == "learned" && overlay_seg_model.empty())
    fail("overlay.seg_model", "is required for overlay.method learned (a file made by agronav train seg)");
  if (!line_kind.empty() && line_kind != "boundary" && line_kind != "row" && line_kind != "semantic")
    fail("line_kind", "must be boundary, row or semantic");
  if (train.empty()) fail("train", "must list at least one line data set");
  if (iterations < 1) fail("iterations", "must be >= 1");
  if (batch_size < 1) fail("batch_size", "must be >= 1");
  if (!(lr > 0)) fail("lr", "must be > 0");
  if (!(threshold > 0 && threshold < 1)) fail("threshold", "must be in (0, 1)");
  if (validate_every < 1 || checkpoint_every < 1) fail("validate_every / checkpoint_every", "must be >= 1");
  if (output_dir.empty()) fail("output_dir", "must be set");
}

LineTrainConfig LoadLineTrainConfig(const std::string& path) {
  LineTrainConfig c;
  Section top(LoadYamlFile(path), path, "");
  top.Read("backbone", c.backbone);
  top.Read("numangle", c.numangle);
  top.Read("numrho", c.numrho);
  top.ReadPair("input_size", c.input.height, c.input.width, "[height, width]");
  top.Read("line_kind", c.line_kind);
  top.Read("input", c.input_kind);
  Section overlay = top.Child("overlay");
  overlay.Read("method", c.overlay_method);
  overlay.Read("seg_model", c.overlay_seg_model);
  overlay.RejectUnknown();
  top.Read("train", c.train);
  top.Read("validation", c.validation);
  top.Read("iterations", c.iterations);
  top.Read("batch_size", c.batch_size);
  top.Read("lr", c.lr);
  top.Read("flip", c.flip);
  top.Read("prior_bias", c.prior_bias);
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

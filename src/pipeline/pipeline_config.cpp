// YAML -> PipelineOptions. Every key is checked: a typo is an error, not a
// silently ignored setting.
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"
#include "agronav/pipeline.hpp"

namespace agronav {
namespace {

class Section {
 public:
  Section(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), present_(node.IsDefined() && !node.IsNull()), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (present_ && !node_.IsMap()) throw ConfigError(file_ + ": '" + Name("") + "' must be a mapping");
  }

  template <class T>
  void Read(const std::string& key, T& field) {
    known_.insert(key);
    if (!present_ || !node_[key]) return;
    try {
      field = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(file_ + ": '" + Name(key) + "' has a value of the wrong type");
    }
  }

  Section Child(const std::string& key) {
    known_.insert(key);
    return Section(present_ ? node_[key] : YAML::Node(), file_, Name(key));
  }

  // Throws for keys that no Read() or Child() asked for.
  void RejectUnknown() const {
    if (!present_) return;
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (!known_.count(key)) throw ConfigError(file_ + ": unknown key '" + Name(key) + "'");
    }
  }

 private:
  std::string Name(const std::string& key) const {
    if (prefix_.empty()) return key;
    return key.empty() ? prefix_ : prefix_ + "." + key;
  }

  YAML::Node node_;
  bool present_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace

PipelineOptions LoadPipelineOptions(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open config file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  PipelineOptions options;
  Section top(root, path, "");
  std::string method = ToString(options.method);
  top.Read("method", method);
  top.Read("analysis_width", options.analysis_width);

  Section exg = top.Child("excess_green");
  exg.Read("min_exg", options.excess_green.min_exg);
  exg.Read("detect_sky", options.excess_green.detect_sky);
  exg.RejectUnknown();

  Section rows = top.Child("rows");
  rows.Read("roi_top_fraction", options.rows.roi_top_fraction);
  rows.Read("working_width", options.rows.working_width);
  rows.Read("smoothing_fraction", options.rows.smoothing_fraction);
  rows.Read("min_contrast", options.rows.min_contrast);
  rows.Read("min_separation_fraction", options.rows.min_separation_fraction);
  rows.Read("max_tilt_deg", options.rows.max_tilt_deg);
  rows.Read("max_rows", options.rows.max_rows);
  rows.RejectUnknown();

  Section lane = top.Child("lane");
  lane.Read("max_tilt_deg", options.lane.max_tilt_deg);
  lane.Read("top_fraction", options.lane.top_fraction);
  lane.Read("min_width_fraction", options.lane.min_width_fraction);
  lane.Read("centerline_step_px", options.lane.centerline_step_px);
  lane.RejectUnknown();
  top.RejectUnknown();

  try {
    options.method = ParseMethod(method);
    options.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return options;
}

}  // namespace agronav

// YAML -> NavigatorOptions: the pipeline's keys and the tracking section.
#include <string>

#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"
#include "agronav/navigator.hpp"
#include "core/yaml_section.hpp"
#include "runtime/pipeline/pipeline_config.hpp"

namespace agronav {

NavigatorOptions LoadNavigatorOptions(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  Section top(root, path, "");
  NavigatorOptions options;
  options.pipeline = ReadPipelineOptions(top, path);
  Section tracking = top.Child("tracking");
  std::string mode = ToString(options.tracking);
  tracking.Read("mode", mode);
  LaneTrackerOptions& t = options.tracker;
  tracking.Read("offset_noise", t.offset_noise);
  tracking.Read("heading_noise_deg", t.heading_noise_deg);
  tracking.Read("offset_acceleration", t.offset_acceleration);
  tracking.Read("heading_acceleration_deg", t.heading_acceleration_deg);
  tracking.Read("gate", t.gate);
  tracking.Read("coast_s", t.coast_s);
  tracking.Read("reacquire_frames", t.reacquire_frames);
  tracking.RejectUnknown();
  top.RejectUnknown();
  try {
    options.tracking = ParseTracking(mode);
    options.tracker.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return options;
}

}  // namespace agronav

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
  if (root["camera"]) {
    Section camera = top.Child("camera");
    CameraCalibration c;
    camera.Read("width", c.image.width);
    camera.Read("height", c.image.height);
    camera.Read("fx", c.fx);
    camera.Read("fy", c.fy);
    camera.Read("cx", c.cx);
    camera.Read("cy", c.cy);
    camera.Read("distortion", c.distortion);
    camera.Read("height_m", c.height_m);
    camera.Read("pitch_deg", c.pitch_deg);
    camera.Read("roll_deg", c.roll_deg);
    camera.RejectUnknown();
    options.camera = c;
  }
  top.RejectUnknown();
  try {
    options.tracking = ParseTracking(mode);
    options.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return options;
}

}  // namespace agronav

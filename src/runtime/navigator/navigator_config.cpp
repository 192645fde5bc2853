// YAML -> NavigatorOptions: the pipeline's keys, the tracking, camera and stops sections.
#include <string>

#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"
#include "agronav/navigator.hpp"
#include "core/yaml_section.hpp"
#include "runtime/pipeline/pipeline_config.hpp"

namespace agronav {
namespace {

void ReadTracker(Section& section, LaneTrackerOptions& t) {
  section.Read("offset_noise", t.offset_noise);
  section.Read("heading_noise_deg", t.heading_noise_deg);
  section.Read("offset_acceleration", t.offset_acceleration);
  section.Read("heading_acceleration_deg", t.heading_acceleration_deg);
  section.Read("gate", t.gate);
  section.Read("coast_s", t.coast_s);
  section.Read("reacquire_frames", t.reacquire_frames);
  section.Read("width_tolerance", t.width_tolerance);
  section.Read("lane_margin", t.lane_margin);
  section.Read("kind_width_tolerance", t.kind_width_tolerance);
}

void ReadStops(Section section, StopOptions& o) {
  section.Read("enabled", o.enabled);
  section.Read("corridor_margin", o.corridor_margin);
  section.Read("lookahead_m", o.lookahead_m);
  section.Read("lookahead_fraction", o.lookahead_fraction);
  section.Read("min_hazard_pixels", o.min_hazard_pixels);
  section.Read("hazard_frames", o.hazard_frames);
  section.Read("clear_s", o.clear_s);
  section.Read("row_bands", o.row_bands);
  section.Read("row_end_ratio", o.row_end_ratio);
  section.Read("min_row_cover", o.min_row_cover);
  section.Read("row_end_frames", o.row_end_frames);
  section.Read("no_frames_s", o.no_frames_s);
  section.RejectUnknown();
}

NavigatorOptions ReadNavigatorOptions(const YAML::Node& root, const std::string& path) {
  Section top(root, path, "");
  NavigatorOptions options;
  options.pipeline = ReadPipelineOptions(top, path);
  Section tracking = top.Child("tracking");
  std::string mode = ToString(options.tracking);
  tracking.Read("mode", mode);
  ReadTracker(tracking, options.tracker);
  Section ground = tracking.Child("ground");
  ReadTracker(ground, options.ground_tracker);
  ground.RejectUnknown();
  tracking.RejectUnknown();
  ReadStops(top.Child("stops"), options.stops);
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

}  // namespace

NavigatorOptions LoadNavigatorOptions(const std::string& path) { return ReadNavigatorOptions(LoadYamlFile(path), path); }

NavigatorOptions ParseNavigatorOptions(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return ReadNavigatorOptions(root, origin);
}

}  // namespace agronav

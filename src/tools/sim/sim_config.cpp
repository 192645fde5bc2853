// YAML -> SimOptions.
#include <filesystem>

#include "agronav/error.hpp"
#include "agronav/tools/simulation.hpp"
#include "core/yaml_section.hpp"

namespace agronav {

SimOptions LoadSimOptions(const std::string& path) {
  SimOptions o;
  Section top(LoadYamlFile(path), path, "");
  top.Read("output_dir", o.output_dir);
  top.Read("seed", o.seed);
  top.Read("length_m", o.length_m);
  top.Read("speed_mps", o.speed_mps);
  top.Read("fps", o.fps);
  top.ReadPair("size", o.size.width, o.size.height, "[width, height]");
  top.Read("wheelbase_m", o.wheelbase_m);
  top.Read("max_steer_deg", o.max_steer_deg);
  top.Read("pursuit_m", o.pursuit_m);
  top.Read("hazards", o.hazards);
  top.Read("write_video", o.write_video);
  std::string navigator;
  top.Read("navigator_config", navigator);
  top.RejectUnknown();
  if (!navigator.empty()) {
    const std::filesystem::path p(navigator);
    o.navigator = LoadNavigatorOptions(p.is_absolute() ? navigator : (std::filesystem::path(path).parent_path() / p).string());
  }
  try {
    o.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return o;
}

}  // namespace agronav

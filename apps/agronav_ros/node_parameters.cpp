#include "node_parameters.hpp"

#include <set>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav::ros_node {
namespace {

// Map over map key by key; anything else replaces.
void LayOver(YAML::Node base, const YAML::Node& over) {
  for (const auto& item : over) {
    const std::string key = item.first.as<std::string>();
    if (item.second.IsMap() && base[key] && base[key].IsMap()) LayOver(base[key], item.second);
    else base[key] = item.second;
  }
}

double Number(XmlRpc::XmlRpcValue& v, const std::string& name) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw ConfigError(fmt::format("{}: must be a number", name));
}

}  // namespace

YAML::Node ToYaml(const XmlRpc::XmlRpcValue& value, const std::string& name) {
  XmlRpc::XmlRpcValue v = value;  // its accessors are not const
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node list(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) list.push_back(ToYaml(v[i], fmt::format("{}[{}]", name, i)));
      return list;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto& [key, item] : v) map[key] = ToYaml(item, name + "/" + key);
      return map;
    }
    default:
      throw ConfigError(fmt::format("{}: a parameter of a type the navigator has no use for", name));
  }
}

Parameters ReadParameters(const XmlRpc::XmlRpcValue& private_parameters, const std::string& origin) {
  Parameters p;
  XmlRpc::XmlRpcValue params = private_parameters;
  const bool any = params.getType() == XmlRpc::XmlRpcValue::TypeStruct;
  if (any && params.hasMember("config")) {
    if (params["config"].getType() != XmlRpc::XmlRpcValue::TypeString)
      throw ConfigError(origin + "/config: must be a path");
    p.node.config = static_cast<std::string>(params["config"]);
  }
  if (any && params.hasMember("publish_cmd_vel")) {
    if (params["publish_cmd_vel"].getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      throw ConfigError(origin + "/publish_cmd_vel: must be true or false");
    p.node.publish_cmd_vel = static_cast<bool>(params["publish_cmd_vel"]);
  }
  if (any && params.hasMember("speed_mps")) p.node.speed_mps = Number(params["speed_mps"], origin + "/speed_mps");
  if (any && params.hasMember("lookahead_m")) p.node.lookahead_m = Number(params["lookahead_m"], origin + "/lookahead_m");
  if (any && params.hasMember("watchdog_hz")) p.node.watchdog_hz = Number(params["watchdog_hz"], origin + "/watchdog_hz");
  if (any && params.hasMember("threads")) {
    if (params["threads"].getType() != XmlRpc::XmlRpcValue::TypeInt) throw ConfigError(origin + "/threads: must be an integer");
    p.node.threads = static_cast<int>(params["threads"]);
  }
  if (!(p.node.speed_mps >= 0 && p.node.speed_mps <= 5)) throw ConfigError(origin + "/speed_mps: must be in [0, 5]");
  if (!(p.node.lookahead_m > 0.2)) throw ConfigError(origin + "/lookahead_m: must be > 0.2");
  if (!(p.node.watchdog_hz >= 1 && p.node.watchdog_hz <= 100))
    throw ConfigError(origin + "/watchdog_hz: must be in [1, 100]");

  YAML::Node merged(YAML::NodeType::Map);
  if (!p.node.config.empty()) {
    try {
      merged = YAML::LoadFile(p.node.config);
    } catch (const YAML::Exception& e) {
      throw ConfigError(p.node.config + " (" + origin + "/config): cannot be read as YAML: " + e.msg);
    }
    if (!merged.IsMap()) throw ConfigError(p.node.config + " (" + origin + "/config): not a YAML mapping");
  }
  static const std::set<std::string> own = {"config",      "publish_cmd_vel", "speed_mps",
                                            "lookahead_m", "watchdog_hz",     "threads"};
  YAML::Node over(YAML::NodeType::Map);
  if (any)
    for (auto& [key, value] : params)
      if (!own.count(key)) over[key] = ToYaml(value, origin + "/" + key);
  LayOver(merged, over);
  const std::string where = p.node.config.empty() ? origin : fmt::format("{} over {}", origin, p.node.config);
  p.navigator = ParseNavigatorOptions(YAML::Dump(merged), where);
  if (p.node.publish_cmd_vel && !p.navigator.camera)
    throw ConfigError(where + ": publish_cmd_vel needs a calibrated camera (a camera: section, or ~camera/... "
                      "parameters): without one the steering is in pixels, not metres");
  return p;
}

}  // namespace agronav::ros_node

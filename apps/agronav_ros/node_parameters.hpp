// The node's parameters (the private namespace, ~): its own (the topics'
// behaviour and the velocity command) and the navigator's, which mirror
// configs/run.yaml key for key (~method, ~model, ~tracking/mode,
// ~camera/fx, ~stops/lookahead_m, ...) and override the file named by
// ~config. A key the file does not know is an error, as in the file.
#pragma once

#include <string>

#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include "agronav/navigator.hpp"

namespace agronav::ros_node {

struct NodeOptions {
  std::string config;             // ~config: a run.yaml (empty: the pipeline's defaults)
  bool publish_cmd_vel = false;   // ~publish_cmd_vel: also drive (needs a calibrated camera)
  double speed_mps = 0.5;         // ~speed_mps: forward speed while following
  double lookahead_m = 1.5;       // ~lookahead_m: pure pursuit's look-ahead
  double watchdog_hz = 10;        // ~watchdog_hz: how often a stalled camera is checked for
  int threads = 0;                // ~threads: libtorch's and OpenCV's (0: every core)
};

// A parameter tree as YAML (booleans, numbers, strings, lists, maps); throws
// ConfigError naming the parameter for other types.
YAML::Node ToYaml(const XmlRpc::XmlRpcValue& value, const std::string& name);

// Splits the private parameters into the node's options and the navigator's
// (the config file's YAML with the others laid over it, key by key).
struct Parameters {
  NodeOptions node;
  NavigatorOptions navigator;
};
// `private_parameters`: the ~ namespace as one struct (empty when none);
// `origin`: how errors name it. Throws ConfigError.
Parameters ReadParameters(const XmlRpc::XmlRpcValue& private_parameters, const std::string& origin);

}  // namespace agronav::ros_node

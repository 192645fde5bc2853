// The velocity command a base follows (cmd_vel): pure pursuit on the
// tracked ground lane (ground_steering.hpp) at a set speed while following,
// the last command held while the track coasts through a short dropout (its
// prediction knows nothing of the vehicle's own turning), and zero on a
// stop or without a ground lane.
#pragma once

#include <geometry_msgs/Twist.h>

#include "agronav/navigator.hpp"

namespace agronav::ros_node {

class VelocityCommand {
 public:
  VelocityCommand(double speed_mps, double lookahead_m) : speed_mps_(speed_mps), lookahead_m_(lookahead_m) {}
  // REP 103: x forward, angular z > 0 turning left (counter-clockwise).
  geometry_msgs::Twist Update(const NavState& state);
  static geometry_msgs::Twist Zero() { return geometry_msgs::Twist(); }

 private:
  double speed_mps_, lookahead_m_;
  geometry_msgs::Twist last_;
};

}  // namespace agronav::ros_node

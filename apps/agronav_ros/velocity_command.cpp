#include "velocity_command.hpp"

#include "agronav/ground_steering.hpp"

namespace agronav::ros_node {

geometry_msgs::Twist VelocityCommand::Update(const NavState& state) {
  if (state.state == DriveState::kCoast) return last_;
  last_ = Zero();
  if (state.state == DriveState::kFollow && state.ground) {
    last_.linear.x = speed_mps_;
    last_.angular.z = -speed_mps_ * PursuitCurvature(*state.ground, lookahead_m_);  // > 0 right is < 0 in REP 103
  }
  return last_;
}

}  // namespace agronav::ros_node

#include "agronav/ground_steering.hpp"

#include <cmath>

namespace agronav {

std::optional<GroundSteering> GroundSteeringFrom(const LaneBoundaries& lane, ImageSize size, const CameraPose& calibration,
                                                 const LaneOptions& options) {
  CameraPose pose = calibration;
  pose.yaw_deg = pose.lateral_offset_m = pose.forward_m = 0;
  const PinholeCamera camera(pose, size);
  const std::vector<Point> centre = CenterlineFrom(lane, size, options);
  if (centre.size() < 2) return std::nullopt;
  const auto near = camera.GroundAt(centre.back().x, centre.back().y);
  const auto far = camera.GroundAt(centre.front().x, centre.front().y);
  if (!near || !far) return std::nullopt;
  double dx = far->x - near->x, dy = far->y - near->y;
  const double length = std::hypot(dx, dy);
  if (length < 1e-9) return std::nullopt;
  dx /= length;
  dy /= length;
  // The right-hand normal of the lane direction, and the camera at the origin.
  GroundSteering s;
  s.offset_m = near->x * dy - near->y * dx;
  s.heading_deg = std::atan2(dx, dy) * 180.0 / 3.14159265358979323846;
  return s;
}

}  // namespace agronav

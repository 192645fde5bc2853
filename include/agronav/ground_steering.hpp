// Steering in metres and degrees on the ground, for a calibrated camera.
//
// The image lane (lane.hpp) says where the lane lies in pixels; with the
// camera's height, pitch, roll and field of view, its centerline maps onto
// the ground plane. The result is relative to the camera's own heading:
//   offset_m    signed distance from the camera to the lane centre line,
//               perpendicular to the lane (> 0: the lane centre is to the right);
//   heading_deg angle of the lane direction from the camera's forward
//               direction (> 0: the lane heads to the right).
// A camera 0.1 m right of the lane centre and turned 5 degrees right thus
// sees offset_m = -0.1 and heading_deg = -5.
#pragma once

#include <optional>

#include "agronav/camera.hpp"
#include "agronav/lane.hpp"

namespace agronav {

struct GroundSteering {
  double offset_m = 0;
  double heading_deg = 0;
};

// Uses two points of the lane centre: the bottom row and the top of the lane
// region. Nothing when either is at or above the horizon. The pose's yaw,
// lateral offset and forward position are ignored (they are what is measured).
std::optional<GroundSteering> GroundSteeringFrom(const LaneBoundaries& lane, ImageSize size, const CameraPose& calibration,
                                                 const LaneOptions& options = {});

}  // namespace agronav

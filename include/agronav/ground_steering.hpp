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
#include <vector>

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

// A real camera's calibration (OpenCV's model, as cv::calibrateCamera gives
// it) and its mounting: what `camera:` in configs/run.yaml holds.
struct CameraCalibration {
  ImageSize image;              // the frame size the intrinsics are for; other sizes are scaled to it
  double fx = 0, fy = 0;        // focal lengths, pixels
  double cx = 0, cy = 0;        // principal point, pixels
  std::vector<double> distortion;  // k1 k2 p1 p2 [k3]: none, 4 or 5 values
  double height_m = 1.0;        // above the ground
  double pitch_deg = 35.0;      // down from the horizon
  double roll_deg = 0.0;        // clockwise as seen from behind

  // Throws ConfigError naming the field (prefixed "camera.").
  void Validate() const;
  // The ideal camera of these intrinsics (square pixels of focal fx, no
  // distortion) at this mounting, at the world origin looking along +Y.
  CameraPose IdealPose() const;
};

// The same from a lane's centerline points (top to bottom, in the pixels of
// a frame of `size`, distorted as the camera sees): the bottom point and the
// top one are undistorted and laid on the ground. Nothing for fewer than two
// points or a point at or above the horizon.
std::optional<GroundSteering> GroundSteeringFrom(const std::vector<Point>& centerline, ImageSize size,
                                                 const CameraCalibration& camera);

// Pure pursuit on a ground lane: the curvature (1/m, > 0 turning right) of
// the arc from the camera to the point `lookahead_m` ahead of it on the
// lane's centre line (the foot of the perpendicular, then along the lane).
// A vehicle of wheelbase L steers atan(L * curvature); a differential drive
// at speed v turns at v * curvature. lookahead_m > 0.
double PursuitCurvature(const GroundSteering& lane, double lookahead_m);

}  // namespace agronav

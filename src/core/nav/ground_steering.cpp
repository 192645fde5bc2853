#include "agronav/ground_steering.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "agronav/error.hpp"

namespace agronav {
namespace {

// The lane through the ground points under `near` (the bottom) and `far`,
// relative to the camera at the origin looking along +Y.
std::optional<GroundSteering> SteeringOnGround(const PinholeCamera& camera, Point near_pixel, Point far_pixel) {
  const auto near = camera.GroundAt(near_pixel.x, near_pixel.y);
  const auto far = camera.GroundAt(far_pixel.x, far_pixel.y);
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

}  // namespace

std::optional<GroundSteering> GroundSteeringFrom(const LaneBoundaries& lane, ImageSize size, const CameraPose& calibration,
                                                 const LaneOptions& options) {
  CameraPose pose = calibration;
  pose.yaw_deg = pose.lateral_offset_m = pose.forward_m = 0;
  const std::vector<Point> centre = CenterlineFrom(lane, size, options);
  if (centre.size() < 2) return std::nullopt;
  return SteeringOnGround(PinholeCamera(pose, size), centre.back(), centre.front());
}

void CameraCalibration::Validate() const {
  if (image.width <= 0 || image.height <= 0)
    throw ConfigError(fmt::format("camera.width, camera.height = {}x{}: must be > 0 (the calibrated frame size)",
                                  image.width, image.height));
  if (!(fx > 0) || !(fy > 0)) throw ConfigError(fmt::format("camera.fx, camera.fy = {}, {}: must be > 0", fx, fy));
  if (!(cx >= 0 && cx < image.width) || !(cy >= 0 && cy < image.height))
    throw ConfigError(fmt::format("camera.cx, camera.cy = {}, {}: must lie inside the {}x{} frame", cx, cy,
                                  image.width, image.height));
  if (!distortion.empty() && distortion.size() != 4 && distortion.size() != 5)
    throw ConfigError(fmt::format("camera.distortion has {} values: give none, 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 k3)",
                                  distortion.size()));
  if (!(height_m > 0)) throw ConfigError(fmt::format("camera.height_m = {}: must be > 0", height_m));
  if (!(pitch_deg > 0 && pitch_deg <= 90))
    throw ConfigError(fmt::format("camera.pitch_deg = {}: must be in (0, 90] (down from the horizon)", pitch_deg));
}

std::optional<GroundSteering> GroundSteeringFrom(const std::vector<Point>& centerline, ImageSize size,
                                                 const CameraCalibration& camera) {
  if (centerline.size() < 2) return std::nullopt;
  // Into the calibrated frame's pixels, undistorted to normalized coordinates.
  const double sx = double(camera.image.width) / size.width, sy = double(camera.image.height) / size.height;
  const std::vector<cv::Point2d> distorted = {{centerline.back().x * sx, centerline.back().y * sy},
                                              {centerline.front().x * sx, centerline.front().y * sy}};
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(distorted, normalized, k, camera.distortion);
  // An ideal camera of focal fx with square pixels sees them here.
  const auto ideal = [&](const cv::Point2d& n) { return Point{camera.fx * n.x + camera.cx, camera.fx * n.y + camera.cy}; };
  return SteeringOnGround(PinholeCamera(camera.IdealPose(), camera.image), ideal(normalized[0]), ideal(normalized[1]));
}

CameraPose CameraCalibration::IdealPose() const {
  CameraPose pose;
  pose.height_m = height_m;
  pose.pitch_deg = pitch_deg;
  pose.roll_deg = roll_deg;
  pose.focal_px = fx;
  pose.principal_x = cx;
  pose.principal_y = cy;
  return pose;
}

double PursuitCurvature(const GroundSteering& lane, double lookahead_m) {
  assert(lookahead_m > 0);
  const double psi = lane.heading_deg * CV_PI / 180, e = lane.offset_m;
  const double along = std::sqrt(std::max(0.0, lookahead_m * lookahead_m - e * e));
  const double right = e * std::cos(psi) + along * std::sin(psi);
  return 2 * right / (lookahead_m * lookahead_m);
}

}  // namespace agronav

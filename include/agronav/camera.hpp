// A pinhole camera over the ground plane.
//
// World frame: X to the right of the lane, Y forward along the rows, Z up.
// The camera sits at (lateral_offset_m, forward_m, height_m), turned by yaw
// (> 0: towards +X), pitched down by pitch, rolled by roll (> 0: clockwise
// as seen from behind). Image: x right, y down, square pixels; the focal
// length comes from the horizontal field of view unless given in pixels,
// and the principal point is the image centre unless given. Lenses may
// bend the image radially (OpenCV's k1, k2: a point at normalized radius r
// is seen at r * (1 + k1 r^2 + k2 r^4); k1 < 0 is a wide lens's barrel).
#pragma once

#include <optional>

#include "agronav/geometry.hpp"

namespace agronav {

struct CameraPose {
  double height_m = 1.0;
  double pitch_deg = 35.0;  // down from the horizon; 90 looks straight down
  double yaw_deg = 0.0;
  double roll_deg = 0.0;
  double lateral_offset_m = 0.0;
  double forward_m = 0.0;  // position along the rows
  double hfov_deg = 70.0;
  double focal_px = 0;            // > 0: overrides hfov_deg
  double principal_x = -1;        // >= 0: overrides the image centre
  double principal_y = -1;
  // Radial distortion. The model is a lens only while r (1 + k1 r^2 + k2 r^4)
  // grows with r; beyond that radius it folds back, and nothing is seen there.
  double k1 = 0;
  double k2 = 0;
};

// The strongest barrel (the most negative k1, with k2 = 0) whose field still
// holds the whole image: the corners at normalized radius r_c are within the
// largest radius the lens shows, (2/3) / sqrt(3 |k1|), for |k1| <= 4 / (27 r_c^2).
double StrongestBarrelInView(const CameraPose& pose, ImageSize size);

// Immutable once made: safe to share between threads.
class PinholeCamera {
 public:
  PinholeCamera(const CameraPose& pose, ImageSize size);

  // Pixel of a world point, or nothing when it is behind the camera or
  // beyond the lens's field (where its radial model folds back).
  std::optional<Point> Project(double x, double y, double z) const;
  // Depth (distance along the optical axis) of a world point.
  double Depth(double x, double y, double z) const;
  // Ground point (X, Y) seen at pixel (u, v), or nothing at or above the horizon.
  std::optional<Point> GroundAt(double u, double v) const;
  // Unit direction of the ray through pixel (u, v), in world axes.
  void Ray(double u, double v, double direction[3]) const;

  double focal_px() const { return fx_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const double* position() const { return pos_; }

 private:
  // Normalized image point (a, b) of an undistorted one: the lens applied / undone.
  void Distort(double& a, double& b) const;
  void Undistort(double& a, double& b) const;

  double fx_, cx_, cy_;
  double k1_, k2_;
  double max_r2_;  // the lens's field: normalized radius squared where its mapping stops growing
  bool distorted_;
  double pos_[3];
  double right_[3], down_[3], forward_[3];
};

}  // namespace agronav

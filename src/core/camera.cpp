#include "agronav/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace agronav {
namespace {

constexpr double kRadPerDeg = 0.017453292519943295;

double Dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The smallest s = r^2 > 0 where d/dr [r (1 + k1 r^2 + k2 r^4)] = 1 + 3 k1 s + 5 k2 s^2
// reaches 0, or infinity where it never does.
double FoldRadiusSquared(double k1, double k2) {
  const double a = 5 * k2, b = 3 * k1;
  if (a == 0) return b < 0 ? -1 / b : std::numeric_limits<double>::infinity();
  const double disc = b * b - 4 * a;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  for (const double root : {(-b - std::sqrt(disc)) / (2 * a), (-b + std::sqrt(disc)) / (2 * a)})
    if (root > 0) best = std::min(best, root);
  return best;
}

}  // namespace

PinholeCamera::PinholeCamera(const CameraPose& pose, ImageSize size) {
  fx_ = pose.focal_px > 0 ? pose.focal_px : (size.width / 2.0) / std::tan(0.5 * pose.hfov_deg * kRadPerDeg);
  cx_ = pose.principal_x >= 0 ? pose.principal_x : (size.width - 1) / 2.0;
  cy_ = pose.principal_y >= 0 ? pose.principal_y : (size.height - 1) / 2.0;
  k1_ = pose.k1;
  k2_ = pose.k2;
  distorted_ = k1_ != 0 || k2_ != 0;
  max_r2_ = FoldRadiusSquared(k1_, k2_);
  pos_[0] = pose.lateral_offset_m;
  pos_[1] = pose.forward_m;
  pos_[2] = pose.height_m;
  const double yaw = pose.yaw_deg * kRadPerDeg, pitch = pose.pitch_deg * kRadPerDeg, roll = pose.roll_deg * kRadPerDeg;
  const double f[3] = {std::sin(yaw) * std::cos(pitch), std::cos(yaw) * std::cos(pitch), -std::sin(pitch)};
  const double r[3] = {std::cos(yaw), -std::sin(yaw), 0};
  // down = forward x right, so (right, down, forward) is right-handed.
  const double d[3] = {f[1] * r[2] - f[2] * r[1], f[2] * r[0] - f[0] * r[2], f[0] * r[1] - f[1] * r[0]};
  for (int i = 0; i < 3; ++i) {
    forward_[i] = f[i];
    right_[i] = r[i] * std::cos(roll) + d[i] * std::sin(roll);
    down_[i] = d[i] * std::cos(roll) - r[i] * std::sin(roll);
  }
}

std::optional<Point> PinholeCamera::Project(double x, double y, double z) const {
  const double p[3] = {x - pos_[0], y - pos_[1], z - pos_[2]};
  const double zc = Dot(forward_, p);
  if (zc <= 1e-9) return std::nullopt;
  if (!distorted_) return Point{fx_ * Dot(right_, p) / zc + cx_, fx_ * Dot(down_, p) / zc + cy_};
  double a = Dot(right_, p) / zc, b = Dot(down_, p) / zc;
  if (a * a + b * b >= max_r2_) return std::nullopt;
  Distort(a, b);
  return Point{fx_ * a + cx_, fx_ * b + cy_};
}

void PinholeCamera::Distort(double& a, double& b) const {
  const double r2 = a * a + b * b, scale = 1 + r2 * (k1_ + k2_ * r2);
  a *= scale;
  b *= scale;
}

void PinholeCamera::Undistort(double& a, double& b) const {
  // The radius r with r (1 + k1 r^2 + k2 r^4) = r_d, by Newton's method from
  // r_d (the lens's radius mapping is increasing over the view for the
  // bounded coefficients); the direction is the distorted point's.
  const double rd = std::sqrt(a * a + b * b);
  if (rd < 1e-12) return;
  double r = rd;
  for (int i = 0; i < 30; ++i) {
    const double r2 = r * r;
    const double f = r * (1 + r2 * (k1_ + k2_ * r2)) - rd, slope = 1 + r2 * (3 * k1_ + 5 * k2_ * r2);
    if (slope <= 1e-9) break;
    const double step = f / slope;
    r -= step;
    if (std::abs(step) < 1e-15) break;
  }
  a *= r / rd;
  b *= r / rd;
}

double StrongestBarrelInView(const CameraPose& pose, ImageSize size) {
  CameraPose pinhole = pose;
  pinhole.k1 = pinhole.k2 = 0;
  const PinholeCamera camera(pinhole, size);
  const double dx = std::max(camera.cx(), size.width - 1 - camera.cx());
  const double dy = std::max(camera.cy(), size.height - 1 - camera.cy());
  const double corner2 = (dx * dx + dy * dy) / (camera.focal_px() * camera.focal_px());
  return -4.0 / (27.0 * corner2);
}

double PinholeCamera::Depth(double x, double y, double z) const {
  const double p[3] = {x - pos_[0], y - pos_[1], z - pos_[2]};
  return Dot(forward_, p);
}

void PinholeCamera::Ray(double u, double v, double direction[3]) const {
  double a = (u - cx_) / fx_, b = (v - cy_) / fx_;
  if (distorted_) Undistort(a, b);
  double norm = 0;
  for (int i = 0; i < 3; ++i) {
    direction[i] = forward_[i] + a * right_[i] + b * down_[i];
    norm += direction[i] * direction[i];
  }
  norm = std::sqrt(norm);
  for (int i = 0; i < 3; ++i) direction[i] /= norm;
}

std::optional<Point> PinholeCamera::GroundAt(double u, double v) const {
  double dir[3];
  Ray(u, v, dir);
  if (dir[2] >= -1e-12) return std::nullopt;
  const double t = -pos_[2] / dir[2];
  return Point{pos_[0] + t * dir[0], pos_[1] + t * dir[1]};
}

}  // namespace agronav

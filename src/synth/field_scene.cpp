#include "agronav/field_scene.hpp"

#include <cmath>

#include "agronav/classes.hpp"

namespace agronav {
namespace {

constexpr double kRadPerDeg = 0.017453292519943295;
constexpr double kFarM = 80.0;  // ground beyond this fades into the horizon

double Dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Deterministic value noise in [0, 1) from integer cell coordinates.
double Hash(std::int64_t a, std::int64_t b, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    (static_cast<std::uint64_t>(b) + 0x632BE59BD9B4E019ULL + (std::uint64_t(seed) << 32));
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) / 9007199254740992.0;
}

double CellNoise(double x, double y, double cell, std::uint32_t seed) {
  return Hash(static_cast<std::int64_t>(std::floor(x / cell)), static_cast<std::int64_t>(std::floor(y / cell)), seed);
}

}  // namespace

PinholeCamera::PinholeCamera(const CameraPose& pose, ImageSize size) {
  fx_ = (size.width / 2.0) / std::tan(0.5 * pose.hfov_deg * kRadPerDeg);
  cx_ = (size.width - 1) / 2.0;
  cy_ = (size.height - 1) / 2.0;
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
  return Point{fx_ * Dot(right_, p) / zc + cx_, fx_ * Dot(down_, p) / zc + cy_};
}

std::optional<Point> PinholeCamera::GroundAt(double u, double v) const {
  const double a = (u - cx_) / fx_, b = (v - cy_) / fx_;
  double dir[3];
  for (int i = 0; i < 3; ++i) dir[i] = forward_[i] + a * right_[i] + b * down_[i];
  if (dir[2] >= -1e-12) return std::nullopt;
  const double t = -pos_[2] / dir[2];
  return Point{pos_[0] + t * dir[0], pos_[1] + t * dir[1]};
}

std::optional<Line> PinholeCamera::GroundLineX(double x, ImageSize size) const {
  // Two ground points in front of the camera define the image line.
  const auto a = Project(x, pos_[1] + 1.0, 0), b = Project(x, pos_[1] + 30.0, 0);
  if (!a || !b) return std::nullopt;
  return ClipToImage(Line{*a, *b}, size);
}

RenderedField RenderFieldScene(const FieldScene& scene) {
  const ImageSize size = scene.size;
  const PinholeCamera camera(scene.camera, size);
  const FieldLayout& field = scene.field;
  const std::uint32_t seed = scene.seed;
  RenderedField out;
  out.image.create(size.height, size.width, CV_8UC3);
  out.labels.create(size.height, size.width, CV_8UC1);

  const cv::Vec3d soil_bgr(55 + 20 * Hash(1, 2, seed), 85 + 25 * Hash(3, 4, seed), 115 + 25 * Hash(5, 6, seed));
  const cv::Vec3d leaf_bgr(40, 150 + 30 * Hash(7, 8, seed), 70);
  const cv::Vec3d horizon_bgr(225, 215, 200), zenith_bgr(200, 140, 80);
  for (int v = 0; v < size.height; ++v) {
    auto* pixel = out.image.ptr<cv::Vec3b>(v);
    auto* label = out.labels.ptr<std::uint8_t>(v);
    for (int u = 0; u < size.width; ++u) {
      const auto ground = camera.GroundAt(u, v);
      const double distance = ground ? std::hypot(ground->x - scene.camera.lateral_offset_m, ground->y - scene.camera.forward_m) : kFarM;
      if (!ground || distance >= kFarM) {
        const double t = std::min(1.0, static_cast<double>(v) / std::max(1, size.height / 2));
        pixel[u] = zenith_bgr * (1 - t) + horizon_bgr * t;
        label[u] = agroscapes::kSky;
        continue;
      }
      const double x = ground->x, y = ground->y;
      // Nearest row centre and the canopy's half width there (plants vary).
      const double k = std::floor(x / field.row_spacing_m);
      const double row_x = (k + 0.5) * field.row_spacing_m;
      const double plant = std::round(y / field.plant_spacing_m);
      const double along = (y - plant * field.plant_spacing_m) / field.plant_spacing_m;  // [-0.5, 0.5]
      const double size_jitter = 0.75 + 0.5 * Hash(static_cast<std::int64_t>(k), static_cast<std::int64_t>(plant), seed);
      const double half_width = 0.5 * field.canopy_width_m * size_jitter * std::sqrt(std::max(0.0, 1 - 2.2 * along * along));
      const bool crop = std::abs(x - row_x) < half_width;
      const double haze = std::min(1.0, distance / kFarM);
      cv::Vec3d colour;
      if (crop) {
        const double shade = 0.7 + 0.5 * CellNoise(x, y, 0.015, seed + 11);
        colour = leaf_bgr * shade;
        label[u] = agroscapes::kCrop;
      } else {
        const double grain = 0.8 + 0.25 * CellNoise(x, y, 0.02, seed + 21) + 0.15 * CellNoise(x, y, 0.15, seed + 31);
        colour = soil_bgr * grain;
        label[u] = agroscapes::kSoil;
      }
      colour = colour * (1 - haze) + horizon_bgr * haze * 0.8;
      pixel[u] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(colour[0]), cv::saturate_cast<std::uint8_t>(colour[1]),
                           cv::saturate_cast<std::uint8_t>(colour[2]));
    }
  }

  // Ground truth: every row centre line in view, and the two around the camera.
  const double spacing = field.row_spacing_m;
  for (int k = -12; k < 12; ++k)
    if (auto line = camera.GroundLineX((k + 0.5) * spacing, size)) out.row_lines.push_back(*line);
  const double lane_k = std::floor(scene.camera.lateral_offset_m / spacing + 0.5);
  const auto left = camera.GroundLineX((lane_k - 0.5) * spacing, size);
  const auto right = camera.GroundLineX((lane_k + 0.5) * spacing, size);
  if (left) out.left_row = *left;
  if (right) out.right_row = *right;
  return out;
}

}  // namespace agronav

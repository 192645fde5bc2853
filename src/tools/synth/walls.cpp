#include "tools/synth/walls.hpp"

#include <algorithm>
#include <cmath>

#include "agronav/classes.hpp"
#include "tools/synth/noise.hpp"

namespace agronav::synth {
namespace {

constexpr double kMaxDistance = 400.0;  // metres: beyond, the ray is taken to meet the ground or sky
constexpr int kMaxWalls = 256;
constexpr double kTrunkRadius = 0.05, kPostRadius = 0.045, kPostAbove = 0.15;

double Lit(const double normal[3], const Sunlight& sun, double ambient) {
  const double d = normal[0] * sun.direction[0] + normal[1] * sun.direction[1] + normal[2] * sun.direction[2];
  return ambient + (1 - ambient) * sun.strength * std::max(0.0, d) + 0.25 * (1 - sun.strength);
}

// Foliage of a wall at along-row position y and height z.
cv::Vec3d Leaves(const FieldLayout& f, std::uint32_t seed, std::int64_t row, double y, double z) {
  const cv::Vec3d leaf = f.kind == FieldKind::kTrack ? cv::Vec3d(35, 95, 55) : cv::Vec3d(45, 125, 80);
  // Clumps of leaves (a few decimetres) and single leaves (about 3 cm).
  const double big = Fbm(y * 4 + row * 7.3, z * 4, seed + 80);
  const double fine = ValueNoise((y + row * 3.1) * 33, z * 33, seed + 81);
  const double low = 0.75 + 0.25 * std::clamp((z - f.wall_bottom_m) / std::max(0.3, f.wall_top_m - f.wall_bottom_m), 0.0, 1.0);
  return leaf * ((0.45 + 0.35 * big + 0.35 * fine) * low);
}

}  // namespace

bool CastToWalls(const FieldLayout& f, std::uint32_t seed, const Sunlight& sun, const double o[3], const double d[3],
                 WallHit& hit) {
  if (f.wall_top_m <= 0 || std::abs(d[0]) < 1e-9) return false;
  const double s = f.row_spacing_m, w = f.wall_half_width_m;
  const double ground_t = d[2] < 0 ? -o[2] / d[2] : kMaxDistance;
  const int sign = d[0] > 0 ? 1 : -1;
  // From the slab before the first whose far face lies ahead (ragged faces
  // reach past w).
  auto k = static_cast<std::int64_t>(sign > 0 ? std::floor((o[0] - w) / s - 0.5) : std::ceil((o[0] + w) / s - 0.5));
  const double post_top = f.wall_top_m + kPostAbove;
  for (int n = 0; n < kMaxWalls; ++n, k += sign) {
    const double centre = (k + 0.5) * s;
    const double t_centre = (centre - o[0]) / d[0];
    const double y_centre = o[1] + t_centre * d[1];
    // Ragged walls: thickness and top vary along the row.
    const double half = w * (0.8 + 0.4 * ValueNoise(y_centre * 1.7, double(k), seed + 82));
    const double top = f.wall_top_m + 0.25 * (ValueNoise(y_centre * 1.1, double(k) + 0.5, seed + 83) - 0.5);
    const double t_in = std::max(0.0, (centre - sign * half - o[0]) / d[0]);
    const double t_out = (centre + sign * half - o[0]) / d[0];
    if (t_in > std::min(ground_t, kMaxDistance)) return false;  // the ground (or the distance) comes first
    // The canopy: where the ray's height is within [bottom, top] inside the slab.
    double lo = t_in, hi = std::min(t_out, ground_t);
    if (std::abs(d[2]) > 1e-12) {
      const double ta = (f.wall_bottom_m - o[2]) / d[2], tb = (top - o[2]) / d[2];
      lo = std::max(lo, std::min(ta, tb));
      hi = std::min(hi, std::max(ta, tb));
    } else if (o[2] < f.wall_bottom_m || o[2] > top) {
      hi = lo - 1;
    }
    double best = hi >= lo ? lo : kMaxDistance;
    int what = hi >= lo ? 0 : -1;  // 0 canopy, 1 post, 2 trunk
    // Posts and trunks, where the ray crosses the row's centre plane.
    const double z_centre = o[2] + t_centre * d[2];
    if (t_centre > 0 && t_centre < best && z_centre >= 0) {
      if (f.post_spacing_m > 0 && z_centre <= post_top) {
        const double phase = Hash(k, 1, seed + 84) * f.post_spacing_m;
        const double j = std::round((y_centre - phase) / f.post_spacing_m);
        if (std::abs(y_centre - (j * f.post_spacing_m + phase)) < kPostRadius) best = t_centre, what = 1;
      }
      if (what != 1 && f.wall_bottom_m > 0 && z_centre <= f.wall_bottom_m) {
        const double phase = Hash(k, 2, seed + 85) * f.plant_spacing_m;
        const double j = std::round((y_centre - phase) / f.plant_spacing_m);
        const double jitter = (Hash(k, static_cast<std::int64_t>(j), seed + 86) - 0.5) * 0.2 * f.plant_spacing_m;
        if (std::abs(y_centre - (j * f.plant_spacing_m + phase + jitter)) < kTrunkRadius) best = t_centre, what = 2;
      }
    }
    if (what >= 0) {
      hit.distance = best;
      const double y = o[1] + best * d[1], z = o[2] + best * d[2];
      if (what == 1) {
        const double side[3] = {-double(sign), 0, 0};
        hit.colour = cv::Vec3d(120, 132, 140) * ((0.8 + 0.2 * CellNoise(y, z, 0.05, seed + 87)) * Lit(side, sun, 0.55));
        hit.label = agroscapes::kFence;
      } else if (what == 2) {
        const double side[3] = {-double(sign), 0, 0};
        hit.colour = cv::Vec3d(38, 58, 80) * ((0.7 + 0.3 * CellNoise(y, z, 0.03, seed + 88)) * Lit(side, sun, 0.5));
        hit.label = agroscapes::kCrop;
      } else {
        // Which face: the side facing the camera, the top from above, the underside from below.
        const double z_in = o[2] + t_in * d[2];
        double normal[3] = {-double(sign), 0, 0};
        if (z_in > top) normal[0] = 0, normal[2] = 1;
        else if (z_in < f.wall_bottom_m) normal[0] = 0, normal[2] = -1;
        hit.colour = Leaves(f, seed, k, y, z) * Lit(normal, sun, 0.5);
        hit.label = agroscapes::kCrop;
      }
      return true;
    }
    // Past this slab the ray is above every wall and rising: the sky.
    if (d[2] >= 0 && o[2] + t_out * d[2] > post_top) return false;
  }
  return false;
}

}  // namespace agronav::synth

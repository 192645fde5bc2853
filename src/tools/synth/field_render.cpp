// Ground and sky, ray-cast per pixel; then objects, camera effects and the
// ground truth. The per-pixel work runs in parallel over image rows.
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/tools/synth.hpp"
#include "agronav/tools/texture_bank.hpp"
#include "tools/synth/noise.hpp"
#include "tools/synth/objects.hpp"
#include "tools/synth/walls.hpp"

namespace agronav {
namespace {

using synth::CellNoise;
using synth::Fbm;
using synth::Hash;
using synth::Hash4;
using synth::ValueNoise;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDetailM = 60.0;  // beyond this, plants are drawn as their rows' mean colour

struct CropStyle {
  cv::Vec3d leaf;   // BGR
  int lobes;
  double lobe_depth;
  bool band;        // plants merge along the row
};

CropStyle StyleOf(CropLook look) {
  switch (look) {
    case CropLook::kDense: return {{45, 165, 125}, 9, 0.15, true};
    case CropLook::kBushy: return {{40, 125, 55}, 4, 0.3, false};
    case CropLook::kSparse: return {{55, 155, 85}, 6, 0.55, false};
  }
  return {{40, 125, 55}, 4, 0.3, false};
}

cv::Vec3d SoilColour(SoilKind kind) {
  switch (kind) {
    case SoilKind::kDry: return {95, 125, 150};
    case SoilKind::kWet: return {45, 60, 82};
    case SoilKind::kSandy: return {120, 165, 195};
    case SoilKind::kClay: return {68, 92, 140};
  }
  return {95, 125, 150};
}

// sqrt(a^2 + b^2) without std::hypot's overflow care, which costs a lot per pixel.
inline double Length(double a, double b) { return std::sqrt(a * a + b * b); }

// A lobed outline: 1 + depth * sin(lobes * theta + phase) for the direction
// (ax, ay) / r, with the phase given as a random point (pu, pv) in the unit
// square. Computed as the imaginary part of a complex power, without atan2
// or sin: this runs for every pixel near a plant.
double LobedEdge(double ax, double ay, double r, int lobes, double depth, double pu, double pv) {
  if (r < 1e-12) return 1 + depth;
  const double c = ax / r, s = ay / r;
  double re = 1, im = 0;
  for (int i = 0; i < lobes; ++i) {
    const double t = re * c - im * s;
    im = re * s + im * c;
    re = t;
  }
  const double norm = Length(pu - 0.5, pv - 0.5) + 1e-9;
  const double pc = (pu - 0.5) / norm, ps = (pv - 0.5) / norm;
  return 1 + depth * (re * ps + im * pc);
}

double Smoothstep(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v * v * (3 - 2 * v);
}

// Everything the per-pixel shader needs, computed once per scene.
struct Shader {
  const FieldScene& scene;
  const PinholeCamera& camera;
  CropStyle style;
  cv::Vec3d soil;
  double mean_half_width;  // of a row's foliage
  double max_half_width;
  double lane_centre;      // X of the lane's centre at Y = 0 (curvature apart)
  double track_half_width;
  bool walls;              // vines or hedges stand on the rows
  bool ground_crops;       // plants grow on the ground's rows
  synth::Sunlight sun;
  cv::Vec3d horizon{225, 215, 200}, zenith{195, 135, 75};
  // Real surfaces, where a texture bank is given (else none: procedural grain).
  const SurfaceTexture* soil_texture = nullptr;
  const SurfaceTexture* leaf_texture = nullptr;
  double soil_texel_m = 0, leaf_texel_m = 0;  // ground size of one texel
  double texture_turn[2] = {1, 0};            // cos, sin of the textures' angle to the rows
  cv::Vec3d leaf;                             // leaf colour (the style's, towards the texture's)

  Shader(const FieldScene& s, const PinholeCamera& c, const TextureBank* textures = nullptr)
      : scene(s), camera(c), style(StyleOf(s.field.look)), soil(SoilColour(s.field.soil)), leaf(style.leaf) {
    const FieldLayout& f = s.field;
    walls = f.wall_top_m > 0;
    // The sun from the scene's seed (no draw of the sampler's: earlier scenes stay as they were).
    const double azimuth = 2 * kPi * Hash(0, 0, s.seed + 70), elevation = (20 + 50 * Hash(0, 1, s.seed + 70)) * kPi / 180;
    sun = {{std::cos(elevation) * std::sin(azimuth), std::cos(elevation) * std::cos(azimuth), std::sin(elevation)},
           std::clamp(1 - s.look.cloud_cover, 0.0, 1.0)};
    mean_half_width = 0.5 * f.canopy_width_m * f.growth;
    ground_crops = !walls && mean_half_width > 0;
    max_half_width = mean_half_width * 1.25 * (1 + style.lobe_depth);
    // The lane is the one the camera sees at the bottom centre of the image
    // (where a lane detector looks); a camera that sees no ground there uses
    // its own position.
    const auto seen = c.GroundAt((s.size.width - 1) / 2.0, s.size.height - 1);
    const double x = seen ? seen->x : s.camera.lateral_offset_m, y = seen ? seen->y : s.camera.forward_m;
    lane_centre = std::round((x - f.curvature_per_m * y * y) / f.row_spacing_m) * f.row_spacing_m;
    track_half_width = 0.5 * std::max(0.08, std::min(0.3, f.row_spacing_m - 2 * mean_half_width));
    if (textures) ChooseTextures(*textures);
  }

  // One soil and one leaf patch per scene, their scale on the ground and how
  // far their real colour replaces the kind's, from the scene's seed (no draw
  // of the sampler's, so scenes are the same scenes with or without a bank).
  void ChooseTextures(const TextureBank& bank) {
    auto draw = [&](int i) { return Hash(0, i, scene.seed + 71); };
    const double turn = 2 * kPi * draw(6);
    texture_turn[0] = std::cos(turn), texture_turn[1] = std::sin(turn);
    auto pick = [&](const std::vector<SurfaceTexture>& all, int i) {
      return &all[std::min(all.size() - 1, static_cast<size_t>(draw(i) * all.size()))];
    };
    if (!bank.soil.empty()) {
      soil_texture = pick(bank.soil, 0);
      soil_texel_m = (0.12 + 0.23 * draw(1)) / soil_texture->size();  // a patch covers 0.12-0.35 m
      const double real = 0.3 + 0.7 * draw(2);
      soil = soil * (1 - real) + soil_texture->mean_bgr() * real;
    }
    if (!bank.leaf.empty()) {
      leaf_texture = pick(bank.leaf, 3);
      leaf_texel_m = (0.05 + 0.1 * draw(4)) / leaf_texture->size();  // 5-15 cm
      const double real = 0.6 * draw(5);
      leaf = style.leaf * (1 - real) + leaf_texture->mean_bgr() * real;
    }
  }

  // A texture's detail at ground point (x, y) for a pixel `pixel_m` wide
  // there; `salt` lays the patch out anew (weeds, grass).
  // The texture's cells are turned against the rows (by the scene's seed), so
  // that their lattice never lines up with them.
  cv::Vec3d DetailAt(const SurfaceTexture& t, double texel_m, double x, double y, double pixel_m,
                     std::uint32_t salt = 0) const {
    const double u = texture_turn[0] * x - texture_turn[1] * y, v = texture_turn[1] * x + texture_turn[0] * y;
    return t.Scattered(u / texel_m, v / texel_m, pixel_m / texel_m, scene.seed + 72 + salt);
  }

  // The ground size of a pixel at `distance`: across the view, stretched
  // along it by the grazing angle (their geometric mean, for one isotropic
  // texture level).
  double PixelOnGround(double distance) const {
    return distance / camera.focal_px() * std::sqrt(std::max(1.0, distance / std::max(0.2, scene.camera.height_m)));
  }

  // Crop at ground point (x, y)? Sets the leaf shade in [0, 1].
  bool Crop(double x, double y, double& shade) const {
    const FieldLayout& f = scene.field;
    if (!ground_crops || y > f.rows_end_m) return false;  // no plants on the ground's rows, or the headland
    const std::uint32_t seed = scene.seed;
    const double xc = x - f.curvature_per_m * y * y;
    const double k = std::floor(xc / f.row_spacing_m);
    const double dx = xc - (k + 0.5) * f.row_spacing_m;
    if (std::abs(dx) > max_half_width) return false;
    const auto row = static_cast<std::int64_t>(k);
    const double ps = f.plant_spacing_m;
    const double phase = Hash(row, 0, seed + 2) * ps;
    const double j = std::round((y - phase) / ps);
    for (double jj = j - 1; jj <= j + 1; ++jj) {
      // gap, position jitter, size, lobe phase
      const synth::Uniform4 h = Hash4(row, static_cast<std::int64_t>(jj), seed + 3);
      const double lobe_phase = Hash(row, static_cast<std::int64_t>(jj), seed + 4);
      if (h.v[0] < f.gap_probability) continue;
      const double yc = jj * ps + phase + (h.v[1] - 0.5) * 0.3 * ps;
      const double r_across = mean_half_width * (0.75 + 0.5 * h.v[2]);
      const double r_along = style.band ? std::max(r_across, 0.8 * ps) : r_across;
      const double ax = dx / r_across, ay = (y - yc) / r_along;
      const double r = Length(ax, ay);
      if (r > 1 + style.lobe_depth) continue;
      const double edge = LobedEdge(ax, ay, r, style.lobes, style.lobe_depth, h.v[3], lobe_phase);
      if (r < edge) {
        shade = 1 - r / edge;
        return true;
      }
    }
    return false;
  }

  // Distance from a row's centre at which its foliage covers half of the
  // row's length: the crop / soil boundary of the ground truth.
  double EdgeHalfWidth() const {
    const FieldLayout& f = scene.field;
    constexpr int kSamples = 2000;
    const double length = 200 * f.plant_spacing_m;
    // Along a stretch of row 0 (behind the camera, never past a headland),
    // dx from its centre wherever it bends.
    auto covered_half = [&](double dx) {
      double shade = 0;
      int covered = 0;
      for (int i = 0; i < kSamples; ++i) {
        const double y = -100.0 - length * i / kSamples;
        covered += Crop(0.5 * f.row_spacing_m + dx + f.curvature_per_m * y * y, y, shade);
      }
      return 2 * covered >= kSamples;
    };
    // Cover falls with the distance from the row centre: bisect to 1 mm.
    double lo = 0, hi = max_half_width;
    while (hi - lo > 0.001) {
      const double mid = 0.5 * (lo + hi);
      (covered_half(mid) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  // The lane's half width between its two boundaries (the truth's lane).
  double LaneHalfWidth() const {
    const FieldLayout& f = scene.field;
    switch (f.kind) {
      case FieldKind::kMulch: return 0.5 * f.row_spacing_m - BedHalfWidth();
      case FieldKind::kVineyard: return 0.5 * f.row_spacing_m - f.wall_half_width_m;
      case FieldKind::kTrack: return f.track_half_width_m;
      default: return 0.5 * f.row_spacing_m - EdgeHalfWidth();
    }
  }

  bool OnBed(double x, double y) const {
    return scene.field.kind == FieldKind::kMulch && std::abs(AcrossRow(x, y)) < BedHalfWidth();
  }

  // A mulch bed's footprint: its top and its sloping sides.
  double BedHalfWidth() const { return scene.field.bed_half_width_m + 0.5 * scene.field.ridge_height_m; }

  // Signed distance from the nearest row centre, across the rows.
  double AcrossRow(double x, double y) const {
    const FieldLayout& f = scene.field;
    const double xc = x - f.curvature_per_m * y * y;
    return xc - (std::floor(xc / f.row_spacing_m) + 0.5) * f.row_spacing_m;
  }

  // Things scattered on the ground: at most one per cell of size `cell`,
  // present with `density`, its centre within `jitter` of the cell centre.
  // Fills the centre and the cell's random values (v[2], v[3] are free).
  bool Scattered(double x, double y, double cell, double jitter, double density, std::uint32_t salt, double& cx,
                 double& cy, synth::Uniform4& h) const {
    const auto a = static_cast<std::int64_t>(std::floor(x / cell)), b = static_cast<std::int64_t>(std::floor(y / cell));
    // Presence in full precision (densities are small), then the rest.
    if (Hash(a, b, scene.seed + salt) >= density) return false;
    h = Hash4(a, b, scene.seed + salt + 1);
    cx = (a + 0.5) * cell + (h.v[0] - 0.5) * jitter;
    cy = (b + 0.5) * cell + (h.v[1] - 0.5) * jitter;
    return true;
  }

  // Weed between the rows at (x, y)?
  bool Weed(double x, double y) const {
    const FieldLayout& f = scene.field;
    double cx, cy;
    synth::Uniform4 h;
    if (!Scattered(x, y, 0.2, 0.1, f.weed_density, 7, cx, cy, h)) return false;
    const double radius = (0.015 + 0.03 * h.v[2]) * f.growth;
    const double r = Length(x - cx, y - cy);
    if (r > 1.5 * radius) return false;
    return r < radius * LobedEdge(x - cx, y - cy, r, 5, 0.45, h.v[3], h.v[0]);
  }

  bool Stone(double x, double y, double& grey) const {
    double cx, cy;
    synth::Uniform4 h;
    if (!Scattered(x, y, 0.12, 0.05, scene.field.stone_density, 12, cx, cy, h)) return false;
    const double radius = 0.008 + 0.022 * h.v[2];
    const double e = Length((x - cx) / radius, (y - cy) / (0.7 * radius));
    grey = 140 + 70 * h.v[3] - 40 * e;
    return e < 1;
  }

  cv::Vec3d Soil(double x, double y, double pixel_m) const {
    const std::uint32_t seed = scene.seed;
    cv::Vec3d colour;
    if (soil_texture) {
      // The real grain over the field's slow moisture patches (as bright on
      // average as the procedural grain, 0.88).
      const double moisture = 0.68 + 0.4 * ValueNoise(x * 6, y * 6, seed + 20);
      colour = soil.mul(DetailAt(*soil_texture, soil_texel_m, x, y, pixel_m)) * moisture;
    } else {
      colour = soil * (0.72 + 0.32 * ValueNoise(x * 6, y * 6, seed + 20) + 0.18 * (CellNoise(x, y, 0.012, seed + 21) - 0.5));
    }
    if (scene.field.tyre_tracks) {
      const FieldLayout& f = scene.field;
      const double gauge = 2 * f.row_spacing_m;
      const double centre = lane_centre + f.curvature_per_m * y * y;
      for (double track : {centre - gauge, centre + gauge}) {
        if (std::abs(x - track) < track_half_width) {
          const bool tread = std::fmod(std::abs(y) + 10 * f.row_spacing_m, 0.18) < 0.06;
          colour *= tread ? 0.62 : 0.78;
        }
      }
    }
    return colour;
  }

  // Straw and stalks left from the last crop.
  bool Residue(double x, double y) const {
    double cx, cy;
    synth::Uniform4 h;
    if (!Scattered(x, y, 0.05, 0.05, scene.field.residue_density, 13, cx, cy, h)) return false;
    const double angle = kPi * h.v[2], length = 0.015 + 0.03 * h.v[3], width = 0.002 + 0.002 * h.v[3];
    const double along = (x - cx) * std::cos(angle) + (y - cy) * std::sin(angle);
    const double across = -(x - cx) * std::sin(angle) + (y - cy) * std::cos(angle);
    return std::abs(along) < length && std::abs(across) < width;
  }

  cv::Vec3d Grass(double x, double y, double pixel_m) const {
    const double dry = ValueNoise(x * 0.8, y * 0.8, scene.seed + 90);
    const cv::Vec3d colour = cv::Vec3d(45, 140, 85) * (1 - 0.6 * dry) + cv::Vec3d(70, 150, 165) * (0.6 * dry);
    if (leaf_texture)
      return colour.mul(DetailAt(*leaf_texture, leaf_texel_m, x, y, pixel_m, 29)) * (0.75 + 0.2 * ValueNoise(x * 9, y * 9, scene.seed + 91));
    return colour * (0.7 + 0.2 * ValueNoise(x * 9, y * 9, scene.seed + 91) + 0.25 * CellNoise(x, y, 0.012, scene.seed + 92));
  }

  cv::Vec3d Plastic(double x, double y) const {
    const double wrinkle = ValueNoise(x * 3, y * 0.7, scene.seed + 93);
    switch (scene.field.mulch_colour) {
      case 0: return cv::Vec3d(24, 24, 27) + cv::Vec3d(1, 1, 1) * (80 * sun.strength * std::pow(wrinkle, 6));
      case 1: return cv::Vec3d(212, 218, 222) * (0.86 + 0.14 * wrinkle);
      default: return cv::Vec3d(168, 172, 176) + cv::Vec3d(1, 1, 1) * (55 * std::pow(wrinkle, 3));
    }
  }

  // What covers the ground where no plant, weed or stone is: the kind's
  // surface (soil and residue, mulch, grass, the track).
  void Surface(double x, double y, double pixel_m, cv::Vec3d& colour, std::uint8_t& label) const {
    const FieldLayout& f = scene.field;
    label = agroscapes::kSoil;
    const double across = std::abs(AcrossRow(x, y));
    const double lane = 0.5 * f.row_spacing_m - across;  // from the lane's centre
    switch (f.kind) {
      case FieldKind::kMulch:
        colour = across < BedHalfWidth() ? Plastic(x, y) : Soil(x, y, pixel_m);
        return;
      case FieldKind::kVineyard:
        if (across > f.wall_half_width_m + 0.2 && lane < f.grass_cover * (0.5 * f.row_spacing_m - f.wall_half_width_m - 0.2)) {
          colour = Grass(x, y, pixel_m);
          label = agroscapes::kWeed;
        } else {
          colour = Soil(x, y, pixel_m);
        }
        return;
      case FieldKind::kTrack:
        if (lane < f.track_half_width_m) {
          const bool rut = std::abs(lane - 0.55 * f.track_half_width_m) < 0.13;
          if (f.grass_cover > 0.5 && lane < 0.2) {
            colour = Grass(x, y, pixel_m);
            label = agroscapes::kWeed;
          } else {
            colour = Soil(x, y, pixel_m) * (rut ? 0.8 : 1.12);
          }
        } else {
          colour = Grass(x, y, pixel_m);
          label = agroscapes::kWeed;
        }
        return;
      default:
        colour = f.residue_density > 0 && Residue(x, y) ? cv::Vec3d(140, 185, 210) * (0.8 + 0.3 * CellNoise(x, y, 0.01, scene.seed + 94))
                                                         : Soil(x, y, pixel_m);
        return;
    }
  }

  // Light on the ground's relief (ridges, beds) and under walls, relative to
  // flat open ground; fades to 1 far away, where the relief is finer than a pixel.
  double Relief(double x, double y, double distance) const {
    const FieldLayout& f = scene.field;
    double normal[3] = {0, 0, 1}, occlusion = 1;
    const double across = AcrossRow(x, y);
    if (f.kind == FieldKind::kRidges) {
      const double phase = 2 * kPi * across / f.row_spacing_m;  // 0 on the crest
      const double slope = -f.ridge_height_m * kPi / f.row_spacing_m * std::sin(phase);
      const double n = std::sqrt(1 + slope * slope);
      normal[0] = -slope / n, normal[2] = 1 / n;
      occlusion = 0.78 + 0.22 * 0.5 * (1 + std::cos(phase));  // furrows darker
    } else if (f.kind == FieldKind::kMulch) {
      const double a = std::abs(across);
      if (a > f.bed_half_width_m && a < BedHalfWidth()) normal[0] = (across > 0 ? 0.87 : -0.87), normal[2] = 0.5;
    } else if (walls) {
      const double gap = std::abs(across) - f.wall_half_width_m;
      occlusion = 0.6 + 0.4 * Smoothstep(gap / (0.5 * f.wall_top_m));
    } else {
      return 1.0;
    }
    auto lit = [&](const double* n) {
      const double d = n[0] * sun.direction[0] + n[1] * sun.direction[1] + n[2] * sun.direction[2];
      return 0.5 * (1 + n[2]) + sun.strength * std::max(0.0, d);
    };
    const double up[3] = {0, 0, 1};
    const double relief = occlusion * lit(normal) / lit(up);
    const double fade = std::clamp((distance - 20.0) / 30.0, 0.0, 1.0);
    return relief * (1 - fade) + fade;
  }

  cv::Vec3d Haze(const cv::Vec3d& colour, double distance) const {
    const double haze = distance / (distance + 80.0);  // aerial perspective
    return colour * (1 - 0.85 * haze) + horizon * (0.85 * haze);
  }

  // Shadows on the ground: clouds and the vehicle carrying the camera.
  double Light(double x, double y) const {
    const SceneLook& look = scene.look;
    double light = 1.0;
    if (look.cloud_shadows > 0)
      light -= look.cloud_shadows * Smoothstep((ValueNoise(x / 9, y / 9, scene.seed + 30) - 0.45) * 5);
    if (look.camera_shadow) {
      const CameraPose& p = scene.camera;
      const double h = std::max(0.5, p.height_m);
      const double e = Length((x - p.lateral_offset_m) / (0.5 * h), (y - p.forward_m - 1.1 * h) / (0.9 * h));
      light -= 0.45 * (1 - Smoothstep((e - 0.85) * 6));
    }
    return light;
  }

  void Ground(double x, double y, double distance, cv::Vec3d& colour, std::uint8_t& label) const {
    double shade = 0, grey = 0;
    const double pixel_m = soil_texture || leaf_texture ? PixelOnGround(distance) : 0;
    if (distance > kDetailM) {
      // Far away: the row's mean cover, a coarse stripe.
      const bool crop = ground_crops && std::abs(AcrossRow(x, y)) < mean_half_width && y <= scene.field.rows_end_m;
      if (crop) {
        colour = leaf * 0.8;
        label = agroscapes::kCrop;
      } else {
        Surface(x, y, pixel_m, colour, label);
      }
    } else if (Crop(x, y, shade)) {
      if (leaf_texture) {
        colour = leaf.mul(DetailAt(*leaf_texture, leaf_texel_m, x, y, pixel_m)) * (0.62 + 0.45 * shade);
      } else {
        colour = leaf * ((0.62 + 0.45 * shade) * (0.82 + 0.3 * CellNoise(x, y, 0.01, scene.seed + 40)));
      }
      label = agroscapes::kCrop;
    } else if (OnBed(x, y)) {
      Surface(x, y, pixel_m, colour, label);  // plastic: no weed or stone comes through
    } else if (Weed(x, y)) {
      const cv::Vec3d weed(60, 150, 110);
      colour = leaf_texture ? weed.mul(DetailAt(*leaf_texture, leaf_texel_m, x, y, pixel_m, 57))
                            : weed * (0.8 + 0.3 * CellNoise(x, y, 0.008, scene.seed + 41));
      label = agroscapes::kWeed;
    } else if (Stone(x, y, grey)) {
      colour = cv::Vec3d(grey, grey, grey * 1.03);
      label = agroscapes::kSoil;
    } else {
      Surface(x, y, pixel_m, colour, label);
    }
    colour *= Light(x, y) * Relief(x, y, distance);
    colour = Haze(colour, distance);
  }

  void Sky(const double dir[3], cv::Vec3d& colour, std::uint8_t& label) const {
    const double elevation = std::asin(std::clamp(dir[2], -1.0, 1.0));
    const double azimuth = std::atan2(dir[0], dir[1]);
    const SceneLook& look = scene.look;
    if (look.tree_line) {
      const double top = 0.006 + 0.03 * Fbm(azimuth * 14, 3.3, scene.seed + 50);
      if (elevation < top) {
        colour = cv::Vec3d(38, 72, 45) * (0.7 + 0.4 * Fbm(azimuth * 90, elevation * 90, scene.seed + 51));
        colour = colour * 0.6 + horizon * 0.4;  // aerial perspective
        label = agroscapes::kOther;
        return;
      }
    }
    const double t = Smoothstep(std::max(0.0, elevation) / 0.7);
    colour = horizon * (1 - t) + zenith * t;
    if (look.cloud_cover > 0) {
      const double z = std::max(dir[2], 0.03);
      const double n = Fbm(dir[0] / z * 0.8, dir[1] / z * 0.8, scene.seed + 52);
      const double w = Smoothstep((n - (1 - look.cloud_cover)) / 0.18);
      const double grey = 235 - 60 * look.cloud_cover * Fbm(dir[0] / z * 2.1, dir[1] / z * 2.1, scene.seed + 53);
      colour = colour * (1 - w) + cv::Vec3d(grey, grey, grey) * w;
    }
    label = agroscapes::kSky;
  }
};

void RenderGroundAndSky(const FieldScene& scene, const PinholeCamera& camera, const TextureBank* textures,
                        cv::Mat& image, cv::Mat& labels) {
  const Shader shader(scene, camera, textures);
  const double* pos = camera.position();
  cv::parallel_for_(cv::Range(0, scene.size.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* pixel = image.ptr<cv::Vec3b>(v);
      auto* label = labels.ptr<std::uint8_t>(v);
      for (int u = 0; u < scene.size.width; ++u) {
        double dir[3];
        camera.Ray(u, v, dir);
        cv::Vec3d colour;
        synth::WallHit wall;
        if (shader.walls && synth::CastToWalls(scene.field, scene.seed, shader.sun, pos, dir, wall)) {
          colour = shader.Haze(wall.colour, wall.distance);
          label[u] = wall.label;
        } else if (dir[2] < -1e-6) {
          const double t = -pos[2] / dir[2];  // the ray is a unit vector: t is the distance
          shader.Ground(pos[0] + t * dir[0], pos[1] + t * dir[1], t, colour, label[u]);
        } else {
          shader.Sky(dir, colour, label[u]);
        }
        pixel[u] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(colour[0]), cv::saturate_cast<std::uint8_t>(colour[1]),
                             cv::saturate_cast<std::uint8_t>(colour[2]));
      }
    }
  });
}

void ApplyCameraEffects(const FieldScene& scene, cv::Mat& image) {
  const SceneLook& look = scene.look;
  // Light level and colour temperature: one saturating per-channel scale.
  const double warm = 0.12 * look.warmth;
  const cv::Matx33f gain(float(look.brightness * (1 - warm)), 0, 0, 0, float(look.brightness), 0, 0, 0,
                         float(look.brightness * (1 + warm)));
  cv::transform(image, image, gain);
  if (look.blur_px > 0.05) cv::GaussianBlur(image, image, cv::Size(0, 0), look.blur_px);
  if (look.motion_blur_px >= 2) {
    const int k = static_cast<int>(std::lround(look.motion_blur_px));
    cv::blur(image, image, cv::Size(k, 1));
  }
  if (look.noise_sigma > 0) {
    // Unit Gaussian noise from one fixed tile, read at a per-image offset:
    // as random to the eye, and far cheaper than drawing every pixel.
    static const cv::Mat tile = [] {
      cv::Mat t(251, 257, CV_32FC3);
      cv::RNG(20230617).fill(t, cv::RNG::NORMAL, 0, 1);
      return t;
    }();
    const std::uint64_t h = static_cast<std::uint64_t>(Hash(scene.seed, look.noise_seed, 61) * 4294967296.0);
    const int ox = static_cast<int>(h % tile.cols), oy = static_cast<int>((h >> 16) % tile.rows);
    const float sigma = static_cast<float>(look.noise_sigma);
    cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        auto* p = image.ptr<cv::Vec3b>(y);
        const auto* n = tile.ptr<cv::Vec3f>((y + oy) % tile.rows);
        for (int x = 0; x < image.cols; ++x) {
          const cv::Vec3f& v = n[(x + ox) % tile.cols];
          for (int c = 0; c < 3; ++c) p[x][c] = cv::saturate_cast<std::uint8_t>(p[x][c] + sigma * v[c]);
        }
      }
    });
  }
  if (look.jpeg_quality > 0) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, look.jpeg_quality});
    image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
}

FieldTruth TruthOf(const FieldScene& scene, const PinholeCamera& camera) {
  const FieldLayout& f = scene.field;
  const CameraPose& pose = scene.camera;
  const double s = f.row_spacing_m, c = f.curvature_per_m;
  FieldTruth truth;
  // Rows within 60 m sideways (more than any view here covers).
  const int first = static_cast<int>(std::floor((pose.lateral_offset_m - 60) / s));
  for (int k = first; k < first + static_cast<int>(120 / s); ++k)
    if (auto line = ImageOfGroundCurve(camera, pose, (k + 0.5) * s, c, scene.size)) truth.row_lines.push_back(*line);

  const Shader shader(scene, camera);
  const double free_half = shader.LaneHalfWidth();
  const auto left = ImageOfGroundCurve(camera, pose, shader.lane_centre - free_half, c, scene.size);
  const auto right = ImageOfGroundCurve(camera, pose, shader.lane_centre + free_half, c, scene.size);
  if (left && right) {
    truth.lane = {*left, *right};
    truth.image_lane = EstimateLane({{*left, 1.0, {}}, {*right, 1.0, {}}}, scene.size, {});
    truth.lane_visible = truth.image_lane.status == LaneStatus::kOk;
  }
  const double y = pose.forward_m;
  const double tangent = std::atan(2 * c * y);
  truth.camera_offset_m = (pose.lateral_offset_m - (shader.lane_centre + c * y * y)) * std::cos(tangent);
  truth.camera_heading_deg = pose.yaw_deg - tangent * 180 / kPi;
  return truth;
}

}  // namespace

std::optional<Line> ImageOfGroundCurve(const PinholeCamera& camera, const CameraPose& pose, double x0, double c,
                                       ImageSize size) {
  // The near field: from the ground under the bottom of the image 8 m on
  // (less when the top of the image sees less far).
  const auto bottom = camera.GroundAt((size.width - 1) / 2.0, size.height - 1);
  const double y_near = bottom ? bottom->y : pose.forward_m + 0.5;
  double y_far = y_near + 8.0;
  if (const auto top = camera.GroundAt((size.width - 1) / 2.0, 0); top && top->y < y_far) y_far = top->y;
  if (y_far - y_near < 0.05) y_far = y_near + 0.05;
  std::vector<cv::Point2f> points;
  for (int i = 0; i <= 16; ++i) {
    const double y = y_near + (y_far - y_near) * i / 16.0;
    if (const auto p = camera.Project(x0 + c * y * y, y, 0)) points.emplace_back(p->x, p->y);
  }
  if (points.size() < 2) return std::nullopt;
  cv::Vec4f fit;
  cv::fitLine(points, fit, cv::DIST_L2, 0, 0.01, 0.01);
  return ClipToImage(Line{{fit[2], fit[3]}, {fit[2] + 100.0 * fit[0], fit[3] + 100.0 * fit[1]}}, size);
}

RenderedField RenderFieldScene(const FieldScene& scene, const TextureBank* textures) {
  const PinholeCamera camera(scene.camera, scene.size);
  RenderedField out;
  out.image.create(scene.size.height, scene.size.width, CV_8UC3);
  out.labels.create(scene.size.height, scene.size.width, CV_8UC1);
  RenderGroundAndSky(scene, camera, textures, out.image, out.labels);
  synth::DrawObjects(scene, camera, out.image, out.labels);
  ApplyCameraEffects(scene, out.image);
  out.truth = TruthOf(scene, camera);
  return out;
}

}  // namespace agronav

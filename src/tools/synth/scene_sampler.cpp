// Random scenes for the presets. The ranges follow the paper's data (crops
// canola, flax, strawberry, bean, corn; rows 0.3-0.5 m apart; UGV, hand-held
// and UAV cameras) and what field robots see.
#include <algorithm>
#include <cmath>

#include "agronav/error.hpp"
#include "agronav/tools/synth.hpp"
#include "core/random.hpp"

namespace agronav {
namespace {

constexpr double kPi = 3.14159265358979323846;

CameraPose GroundCamera(Random& r) {
  CameraPose p;
  p.height_m = r.Uniform(0.4, 1.6);  // UGV 0.4-1.0 m, hand-held up to 1.6 m
  p.pitch_deg = r.Uniform(12, 45);
  p.yaw_deg = r.Uniform(-8, 8);
  p.roll_deg = r.Uniform(-3, 3);
  p.hfov_deg = r.Uniform(55, 80);
  p.forward_m = r.Uniform(0, 200);
  return p;
}

// From a tractor cab or a tall robot: higher up and looking further ahead,
// the horizon and sky in view (pitched down by 35-90% of the half vertical
// field of view), far rows crowded together.
CameraPose CabCamera(Random& r, ImageSize size) {
  CameraPose p;
  p.height_m = r.Uniform(0.9, 3.0);
  p.hfov_deg = r.Uniform(55, 90);
  const double half_vertical_deg =
      std::atan(std::tan(p.hfov_deg / 2 * kPi / 180) * size.height / size.width) * 180 / kPi;
  p.pitch_deg = r.Uniform(0.35, 0.9) * half_vertical_deg;
  p.yaw_deg = r.Uniform(-8, 8);
  p.roll_deg = r.Uniform(-3, 3);
  p.forward_m = r.Uniform(0, 200);
  return p;
}

CameraPose AerialCamera(Random& r) {
  CameraPose p;
  p.height_m = r.Uniform(2.0, 8.0);  // several rows in view; higher is possible by hand
  p.pitch_deg = r.Uniform(60, 90);
  p.yaw_deg = r.Uniform(-20, 20);
  p.roll_deg = r.Uniform(-4, 4);
  p.hfov_deg = r.Uniform(60, 85);
  p.forward_m = r.Uniform(0, 200);
  return p;
}

FieldLayout SampleField(Random& r) {
  FieldLayout f;
  f.look = static_cast<CropLook>(r.Int(0, 2));
  f.row_spacing_m = r.Uniform(0.3, 0.5);
  switch (f.look) {
    case CropLook::kDense:
      f.canopy_width_m = r.Uniform(0.5, 0.75) * f.row_spacing_m;
      f.plant_spacing_m = r.Uniform(0.05, 0.08);
      break;
    case CropLook::kBushy:
      f.canopy_width_m = r.Uniform(0.35, 0.55) * f.row_spacing_m;
      f.plant_spacing_m = r.Uniform(0.12, 0.25);
      break;
    case CropLook::kSparse:
      f.canopy_width_m = r.Uniform(0.2, 0.35) * f.row_spacing_m;
      f.plant_spacing_m = r.Uniform(0.18, 0.3);
      break;
  }
  f.growth = r.Uniform(0.5, 1.15);
  f.gap_probability = r.Uniform(0, 0.12);
  f.weed_density = r.Uniform(0, 0.08);
  f.curvature_per_m = r.Chance(0.3) ? r.Uniform(-0.006, 0.006) : 0.0;
  f.soil = static_cast<SoilKind>(r.Int(0, 3));
  f.tyre_tracks = r.Chance(0.25);
  f.stone_density = r.Uniform(0, 0.1);
  return f;
}

// The kinds' own fields. Row spacings and shapes follow practice: potato and
// vegetable ridges 0.6-0.95 m apart, strawberry beds 1.1-1.7 m, vine and
// orchard rows 1.8-3 m, farm tracks 2-3.5 m wide.
FieldLayout SampleKindField(Random& r, FieldKind kind) {
  FieldLayout f = SampleField(r);
  f.kind = kind;
  switch (kind) {
    case FieldKind::kRowCrop:
    case FieldKind::kMixed: break;
    case FieldKind::kRidges:
      f.look = CropLook::kSparse;
      f.row_spacing_m = r.Uniform(0.6, 0.95);
      f.ridge_height_m = r.Uniform(0.08, 0.25);
      f.canopy_width_m = r.Uniform(0.06, 0.12);
      f.growth = r.Chance(0.4) ? 0.0 : r.Uniform(0.3, 1.0);  // bare before emergence, or the first leaves
      f.plant_spacing_m = r.Uniform(0.1, 0.3);
      f.gap_probability = r.Uniform(0.1, 0.5);
      f.weed_density = r.Uniform(0, 0.03);
      f.residue_density = r.Chance(0.5) ? r.Uniform(0, 0.2) : 0.0;
      f.tyre_tracks = false;
      break;
    case FieldKind::kSeedlings:
      f.row_spacing_m = r.Uniform(0.25, 0.8);
      f.canopy_width_m = r.Uniform(0.3, 0.5) * f.row_spacing_m;
      f.growth = r.Uniform(0.15, 0.45);
      f.plant_spacing_m = r.Uniform(0.05, 0.25);
      f.residue_density = r.Uniform(0.1, 0.6);
      f.weed_density = r.Uniform(0, 0.05);
      break;
    case FieldKind::kCanopy:
      f.look = r.Chance(0.5) ? CropLook::kDense : CropLook::kBushy;
      f.row_spacing_m = r.Uniform(0.45, 0.8);
      f.growth = r.Uniform(1.0, 1.15);
      f.canopy_width_m = r.Uniform(0.8, 0.95) * f.row_spacing_m / f.growth;
      f.plant_spacing_m = r.Uniform(0.05, 0.12);
      f.gap_probability = r.Uniform(0, 0.03);
      break;
    case FieldKind::kMulch:
      f.look = CropLook::kBushy;
      f.row_spacing_m = r.Uniform(1.1, 1.7);
      f.bed_half_width_m = r.Uniform(0.3, 0.45);
      f.ridge_height_m = r.Uniform(0.1, 0.25);
      f.mulch_colour = r.Int(0, 2);
      f.canopy_width_m = r.Uniform(0.2, 0.32);
      f.growth = r.Uniform(0.4, 1.1);
      f.plant_spacing_m = r.Uniform(0.25, 0.4);
      f.weed_density = r.Uniform(0, 0.02);
      f.curvature_per_m = 0;
      break;
    case FieldKind::kVineyard:
      f.look = CropLook::kBushy;
      f.row_spacing_m = r.Uniform(1.8, 3.0);
      f.wall_half_width_m = r.Uniform(0.2, 0.45);
      f.wall_bottom_m = r.Uniform(0.4, 0.9);
      f.wall_top_m = r.Uniform(1.4, 2.2);
      f.post_spacing_m = r.Uniform(4, 7);
      f.plant_spacing_m = r.Uniform(0.9, 1.5);  // trunks
      f.grass_cover = r.Chance(0.7) ? r.Uniform(0.4, 1.0) : 0.0;
      f.curvature_per_m = 0;
      f.tyre_tracks = false;
      break;
    case FieldKind::kTrack:
      f.row_spacing_m = r.Uniform(3.5, 7.0);
      f.wall_half_width_m = r.Uniform(0.4, 1.0);
      f.wall_top_m = r.Uniform(1.2, 3.0);
      f.track_half_width_m = std::min(r.Uniform(1.0, 1.75), 0.5 * f.row_spacing_m - f.wall_half_width_m - 0.3);
      f.grass_cover = r.Uniform(0, 1);
      f.curvature_per_m = 0;
      f.tyre_tracks = false;
      break;
  }
  return f;
}

SceneLook SampleLook(Random& r, bool aerial) {
  SceneLook l;
  l.brightness = r.Uniform(0.75, 1.25);
  l.warmth = r.Uniform(-0.6, 0.6);
  l.cloud_cover = r.Uniform(0, 0.8);
  l.cloud_shadows = r.Chance(0.3) ? r.Uniform(0.1, 0.4) : 0.0;
  l.camera_shadow = !aerial && r.Chance(0.25);
  l.tree_line = r.Chance(0.7);
  l.blur_px = r.Chance(0.4) ? r.Uniform(0.3, 1.4) : 0.0;
  l.motion_blur_px = r.Chance(0.2) ? r.Uniform(2, 7) : 0.0;
  l.noise_sigma = r.Uniform(0, 6);
  l.jpeg_quality = r.Chance(0.5) ? r.Int(40, 95) : 0;
  return l;
}

void AddObjects(Random& r, FieldScene& scene, bool aerial) {
  const CameraPose& p = scene.camera;
  auto add = [&](ObjectKind kind, double x, double y, double yaw, double length) {
    scene.objects.push_back({kind, x, y, yaw, length, static_cast<std::uint32_t>(r.Next())});
  };
  // Where the camera looks on the ground: the image centre's ground point.
  const double look = aerial ? p.height_m / std::tan(std::max(10.0, p.pitch_deg) * kPi / 180) : 0.0;
  if (r.Chance(aerial ? 0.1 : 0.25))
    add(ObjectKind::kHuman, p.lateral_offset_m + r.Uniform(-3, 3), p.forward_m + (aerial ? look + r.Uniform(-1.5, 1.5) : r.Uniform(3, 20)),
        0, 0);
  if (r.Chance(aerial ? 0.08 : 0.15))
    add(ObjectKind::kVehicle, p.lateral_offset_m + r.Uniform(-8, 8),
        p.forward_m + (aerial ? look + r.Uniform(-3, 3) : r.Uniform(9, 35)), r.Uniform(-180, 180), 0);
  if (!aerial && r.Chance(0.2))
    add(ObjectKind::kBuilding, p.lateral_offset_m + r.Uniform(-40, 40), p.forward_m + r.Uniform(45, 90),
        r.Uniform(-60, 60), 0);
  if (!aerial && r.Chance(0.2))
    add(ObjectKind::kFence, p.lateral_offset_m - r.Uniform(10, 25), p.forward_m + r.Uniform(20, 45), 90,
        r.Uniform(20, 45));
}

// People and vehicles where a stop must see them: in the lane ahead or
// beside it, near and far, one scene in three with both.
void AddHazards(Random& r, FieldScene& scene, bool aerial) {
  const CameraPose& p = scene.camera;
  const double ahead = aerial ? p.height_m / std::tan(std::max(10.0, p.pitch_deg) * kPi / 180) : 0.0;
  auto place = [&](double near_m, double far_m) { return p.forward_m + ahead + r.Uniform(aerial ? -2.0 : near_m, aerial ? 2.0 : far_m); };
  const double choice = r.Uniform(0, 1);
  if (choice < 0.67)
    scene.objects.push_back({ObjectKind::kHuman, p.lateral_offset_m + r.Uniform(-1.5, 1.5), place(1.5, 14), 0, 0,
                             static_cast<std::uint32_t>(r.Next())});
  if (choice > 0.33)
    scene.objects.push_back({ObjectKind::kVehicle, p.lateral_offset_m + r.Uniform(-3.5, 3.5), place(4, 25),
                             r.Uniform(-180, 180), 0, static_cast<std::uint32_t>(r.Next())});
}

// How far from its lane's centre a camera may be and still see the lane.
double LaneFreeHalfWidth(const FieldLayout& f) {
  switch (f.kind) {
    case FieldKind::kMulch: return 0.5 * f.row_spacing_m - f.bed_half_width_m - 0.5 * f.ridge_height_m;
    case FieldKind::kVineyard: return 0.5 * f.row_spacing_m - f.wall_half_width_m - 0.3;
    case FieldKind::kTrack: return f.track_half_width_m - 0.3;
    default: return 0.5 * f.row_spacing_m - 0.55 * f.canopy_width_m * f.growth;
  }
}

constexpr const char* kFieldKinds[] = {"row-crop", "ridges", "seedlings", "canopy", "mulch", "vineyard", "track", "mixed"};

}  // namespace

FieldKind ParseFieldKind(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(FieldKind::kMixed); ++i)
    if (name == kFieldKinds[i]) return static_cast<FieldKind>(i);
  throw ConfigError("field = '" + name + "': must be row-crop, ridges, seedlings, canopy, mulch, vineyard, track or mixed");
}

std::string ToString(FieldKind kind) { return kFieldKinds[static_cast<int>(kind)]; }

Preset ParsePreset(const std::string& name) {
  if (name == "ground") return Preset::kGround;
  if (name == "aerial") return Preset::kAerial;
  if (name == "mixed") return Preset::kMixed;
  if (name == "cab") return Preset::kCab;
  throw ConfigError("preset = '" + name + "': must be ground, aerial, mixed or cab");
}

std::string ToString(Preset preset) {
  switch (preset) {
    case Preset::kGround: return "ground";
    case Preset::kAerial: return "aerial";
    case Preset::kMixed: return "mixed";
    case Preset::kCab: return "cab";
  }
  return "mixed";
}

FieldScene SampleScene(Preset preset, ImageSize size, std::uint32_t seed, bool hazards, FieldKind field) {
  Random r(seed);
  const bool aerial = preset == Preset::kAerial || (preset == Preset::kMixed && r.Chance(0.5));
  FieldScene scene;
  scene.size = size;
  scene.seed = static_cast<std::uint32_t>(r.Next());
  scene.camera = aerial ? AerialCamera(r) : preset == Preset::kCab ? CabCamera(r, size) : GroundCamera(r);
  // Row crops draw as they always have; every other kind draws after them.
  if (field == FieldKind::kMixed) field = static_cast<FieldKind>(r.Int(0, static_cast<int>(FieldKind::kMixed) - 1));
  scene.field = field == FieldKind::kRowCrop ? SampleField(r) : SampleKindField(r, field);
  // Most cameras see soil of their lane at the bottom centre of the image (a
  // robot drives between the rows): place the camera so that this point
  // falls within 80% of the lane's free width. One scene in ten is placed
  // anywhere, so that views of a crop row (no lane) occur too.
  const FieldLayout& f = scene.field;
  // On curved rows the camera follows the rows' local direction.
  const double y0 = scene.camera.forward_m;
  scene.camera.yaw_deg += std::atan(2 * f.curvature_per_m * y0) * 180 / kPi;
  const double free_half = std::max(0.02, LaneFreeHalfWidth(f));
  const auto seen = PinholeCamera(scene.camera, size).GroundAt((size.width - 1) / 2.0, size.height - 1);
  // A camera among walls (vines, hedges) is always in a lane.
  const bool walls = f.wall_top_m > 0;
  if (seen && (!r.Chance(0.1) || walls)) {
    const double lane_centre = f.curvature_per_m * seen->y * seen->y;
    scene.camera.lateral_offset_m = lane_centre - (seen->x - scene.camera.lateral_offset_m) + r.Uniform(-0.8, 0.8) * free_half;
  } else {
    scene.camera.lateral_offset_m = r.Uniform(-0.5, 0.5) * (walls ? 2 * free_half : f.row_spacing_m);
  }
  scene.look = SampleLook(r, aerial);
  AddObjects(r, scene, aerial);
  if (hazards) AddHazards(r, scene, aerial);
  return scene;
}

std::vector<FieldScene> SampleSequence(Preset preset, ImageSize size, std::uint32_t seed, int frames, double fps,
                                       FieldKind field) {
  const FieldScene base = SampleScene(preset, size, seed, false, field);
  Random r(seed ^ 0x5EC0E5CEu);
  const double speed = r.Uniform(0.5, 1.5);  // m/s
  // Drift within the lane: among walls (2-7 m apart) the lane, not the rows' spacing, sets the scale.
  const double s = base.field.wall_top_m > 0 ? 2 * LaneFreeHalfWidth(base.field) : base.field.row_spacing_m;
  const double drift = r.Uniform(0.05, 0.25) * s, drift_period = r.Uniform(6, 14);  // s
  const double wobble = r.Uniform(0.02, 0.08) * s, wobble_period = r.Uniform(1.5, 3.5);
  const double phase1 = r.Uniform(0, 2 * kPi), phase2 = r.Uniform(0, 2 * kPi), phase3 = r.Uniform(0, 2 * kPi);
  const double bump = r.Uniform(0.2, 1.2), bump_hz = r.Uniform(0.8, 2.0);  // degrees, Hz
  std::vector<FieldScene> sequence;
  for (int i = 0; i < frames; ++i) {
    const double t = i / fps;
    FieldScene scene = base;
    const double w1 = 2 * kPi / drift_period, w2 = 2 * kPi / wobble_period;
    const double y = base.camera.forward_m + speed * t;
    scene.camera.forward_m = y;
    // Along the (possibly curved) lane: its centre is at c * y^2 here.
    const double c = base.field.curvature_per_m, y0 = base.camera.forward_m;
    const double start = base.camera.lateral_offset_m - c * y0 * y0;
    scene.camera.lateral_offset_m =
        c * y * y + start * 0.3 + drift * std::sin(w1 * t + phase1) + wobble * std::sin(w2 * t + phase2);
    // Heading follows the path (d offset / d forward) plus the steering's own oscillation.
    const double slope = 2 * c * y + (drift * w1 * std::cos(w1 * t + phase1) + wobble * w2 * std::cos(w2 * t + phase2)) / speed;
    scene.camera.yaw_deg = std::atan(slope) * 180 / kPi + 1.5 * std::sin(w2 * t + phase3);
    scene.camera.pitch_deg = base.camera.pitch_deg + bump * std::sin(2 * kPi * bump_hz * t + phase3);
    scene.camera.roll_deg = base.camera.roll_deg + 0.7 * bump * std::sin(2 * kPi * 1.37 * bump_hz * t + phase1);
    // Sensor noise differs per frame; the field itself does not change.
    scene.look.noise_seed = static_cast<std::uint32_t>(i);
    sequence.push_back(scene);
  }
  return sequence;
}

}  // namespace agronav

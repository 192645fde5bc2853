#include "agronav/tools/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agronav/annotate.hpp"
#include "agronav/camera.hpp"
#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/progress.hpp"
#include "agronav/results.hpp"
#include "agronav/video_writer.hpp"
#include "core/random.hpp"
#include "tools/sim/cross_track_plot.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180;

// The vehicle's true state: position of the camera (on the rear axle),
// heading from +Y towards +X.
struct Pose {
  double x = 0, y = 0, yaw_deg = 0;
};

// Where a hazard is at time `t` since it started to move: it comes in from
// 3 m (people) or 7 m (tractors) beside the lane, stops in its middle for
// dwell_s, and leaves on the other side.
double HazardLateral(const SimHazard& h, double t) {
  const double start = (h.kind == ObjectKind::kHuman ? 3.0 : 7.0) * h.from_side;
  const double to_centre = std::abs(start) / h.speed_mps;
  if (t <= to_centre) return start - h.from_side * h.speed_mps * t;
  if (t <= to_centre + h.dwell_s) return 0;
  return -h.from_side * h.speed_mps * (t - to_centre - h.dwell_s);
}

// The lane's centre line X = c * Y^2 (lane 0) and the vehicle's true errors
// against it: cross-track (> 0: the vehicle right of the centre) and heading.
struct LaneError {
  double cross_track_m = 0, heading_deg = 0;
};
LaneError ErrorOf(const Pose& p, double curvature) {
  const double tangent = std::atan(2 * curvature * p.y);
  return {(p.x - curvature * p.y * p.y) * std::cos(tangent), p.yaw_deg - tangent / kRad};
}

CameraCalibration CalibrationOf(const CameraPose& camera, ImageSize size) {
  CameraCalibration c;
  c.image = size;
  c.fx = c.fy = PinholeCamera(camera, size).focal_px();
  c.cx = (size.width - 1) / 2.0;
  c.cy = (size.height - 1) / 2.0;
  c.height_m = camera.height_m;
  c.pitch_deg = camera.pitch_deg;
  c.roll_deg = camera.roll_deg;
  return c;
}

SimStats StatsOf(std::vector<double> v, bool with_max) {
  SimStats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  std::sort(v.begin(), v.end());
  s.p95 = v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(0.95 * v.size())) - 1)];
  if (with_max) s.max = v.back();
  return s;
}

nlohmann::json SummaryJson(const SimSummary& s) {
  auto r = [](double v) { return std::round(v * 1e5) / 1e5; };
  return {{"distance_m", r(s.distance_m)},
          {"cross_track_m", {{"mean", r(s.cross_track_m.mean)}, {"p95", r(s.cross_track_m.p95)}, {"max", r(s.cross_track_m.max)}}},
          {"heading_deg", {{"mean", r(s.heading_deg.mean)}, {"p95", r(s.heading_deg.p95)}}},
          {"departures", s.departures},
          {"false_stops", s.false_stops},
          {"hazards", {{"total", s.hazards_total}, {"stopped", s.hazards_stopped}, {"max_delay_s", r(s.hazards_max_delay_s)}}}};
}

// Pure pursuit on the tracked ground lane: the steering angle (degrees, > 0
// to the right) that reaches the point pursuit_m ahead on its centre line.
double PursuitSteer(const GroundSteering& lane, const SimOptions& o) {
  const double steer = std::atan(o.wheelbase_m * PursuitCurvature(lane, o.pursuit_m)) / kRad;
  return std::clamp(steer, -o.max_steer_deg, o.max_steer_deg);
}

}  // namespace

void SimOptions::Validate() const {
  auto fail = [](const std::string& field, double v, const std::string& rule) {
    throw ConfigError(fmt::format("{} = {}: {}", field, v, rule));
  };
  if (!(length_m >= 5 && length_m <= 5000)) fail("length_m", length_m, "must be in [5, 5000]");
  if (!(speed_mps > 0 && speed_mps <= 5)) fail("speed_mps", speed_mps, "must be in (0, 5]");
  if (!(fps >= 5 && fps <= 60)) fail("fps", fps, "must be in [5, 60]");
  if (size.width < 64 || size.height < 64) fail("size", size.width, "must be at least 64x64");
  if (!(wheelbase_m > 0)) fail("wheelbase_m", wheelbase_m, "must be > 0");
  if (!(max_steer_deg > 0 && max_steer_deg < 80)) fail("max_steer_deg", max_steer_deg, "must be in (0, 80)");
  if (!(pursuit_m > 0.2)) fail("pursuit_m", pursuit_m, "must be > 0.2");
  if (hazards < 0 || hazards > 100) fail("hazards", hazards, "must be in [0, 100]");
  if (output_dir.empty()) throw ConfigError("output_dir: must be set");
  navigator.Validate();
}

SimField SampleSimField(const SimOptions& o) {
  Random r(o.seed * 2654435761u + 17u);
  SimField f;
  FieldScene& s = f.scene;
  s.size = o.size;
  s.seed = static_cast<std::uint32_t>(r.Next());
  FieldLayout& field = s.field;
  field.look = static_cast<CropLook>(r.Int(0, 2));
  field.row_spacing_m = r.Uniform(0.4, 0.6);
  field.canopy_width_m = r.Uniform(0.3, 0.45) * field.row_spacing_m;
  field.plant_spacing_m = field.look == CropLook::kDense ? r.Uniform(0.05, 0.08) : r.Uniform(0.12, 0.25);
  field.growth = r.Uniform(0.7, 1.1);
  field.gap_probability = r.Uniform(0.02, 0.08);
  field.weed_density = r.Uniform(0.01, 0.05);
  // Half the fields bend: up to about 10 deg of turn over 100 m.
  field.curvature_per_m = r.Chance(0.5) ? r.Uniform(-1, 1) * 0.5 * (10 * kRad) / o.length_m : 0.0;  // 2cL: the turn
  field.soil = static_cast<SoilKind>(r.Int(0, 3));
  field.stone_density = r.Uniform(0, 0.06);
  field.rows_end_m = o.length_m;
  CameraPose& camera = s.camera;
  camera.height_m = r.Uniform(0.8, 1.2);
  camera.pitch_deg = r.Uniform(20, 30);
  camera.hfov_deg = r.Uniform(60, 75);
  s.look.brightness = r.Uniform(0.85, 1.1);
  s.look.warmth = r.Uniform(-0.4, 0.4);
  s.look.cloud_cover = r.Uniform(0, 0.7);
  s.look.cloud_shadows = r.Chance(0.5) ? r.Uniform(0.1, 0.3) : 0.0;
  s.look.noise_sigma = r.Uniform(1, 4);
  f.start_offset_m = r.Uniform(-0.06, 0.06);
  f.start_yaw_deg = r.Uniform(-3, 3);
  // Hazards spread along the rows (not in the first 10 m nor the last 15 m).
  for (int i = 0; i < o.hazards; ++i) {
    SimHazard h;
    h.kind = r.Chance(0.6) ? ObjectKind::kHuman : ObjectKind::kVehicle;
    const double span = std::max(0.0, o.length_m - 25);
    h.at_m = 10 + span * (i + r.Uniform(0.2, 0.8)) / std::max(1, o.hazards);
    h.from_side = r.Chance(0.5) ? 1 : -1;
    h.speed_mps = h.kind == ObjectKind::kHuman ? r.Uniform(0.8, 1.4) : r.Uniform(1.0, 2.0);
    h.dwell_s = h.kind == ObjectKind::kHuman ? r.Uniform(1, 3) : 0;
    f.hazards.push_back(h);
  }
  return f;
}

SimSummary RunSimulation(const SimOptions& o) {
  o.Validate();
  EnsureWritableDirectory(o.output_dir);
  const fs::path dir(o.output_dir);
  const SimField field = SampleSimField(o);
  const FieldLayout& layout = field.scene.field;
  const double c = layout.curvature_per_m;

  NavigatorOptions nav_options = o.navigator;
  nav_options.tracking = Tracking::kOn;
  nav_options.camera = CalibrationOf(field.scene.camera, o.size);
  Navigator navigator(nav_options);
  const StopOptions& stops = nav_options.stops;

  PartialTextFile results((dir / "results.jsonl").string());
  std::unique_ptr<AtomicVideoWriter> video;
  if (o.write_video) video = std::make_unique<AtomicVideoWriter>((dir / "sim.mp4").string(), o.fps);

  const double dt = 1.0 / o.fps;
  // The vehicle's centre is in the crop beyond this cross-track error.
  const double free_half = 0.5 * (layout.row_spacing_m - layout.canopy_width_m * layout.growth);
  const double corridor_half = 0.5 * layout.row_spacing_m * (1 + 2 * stops.corridor_margin);
  // The path the stops watch: lookahead_m, or less where the frame's top
  // row sees less far (the navigator's corridor ends there too).
  const auto top = PinholeCamera(field.scene.camera, o.size).GroundAt((o.size.width - 1) / 2.0, 0);
  const double watched_m = top ? std::min(stops.lookahead_m, top->y - 0.2) : stops.lookahead_m;
  const double max_time = 3 * o.length_m / o.speed_mps + 20 * o.hazards + 30;
  Pose pose{field.start_offset_m, 0, field.start_yaw_deg};
  std::vector<double> started(field.hazards.size(), -1);   // when each began to move
  std::vector<double> entered(field.hazards.size(), -1);   // when each first was in the path
  std::vector<double> stopped_at(field.hazards.size(), -1);  // the first stop for each while in the path
  // Over the frames driven in the rows: the distance, the signed cross-track
  // error, the heading error.
  std::vector<double> driven_m, cross_track, heading;
  SimSummary summary;
  bool outside = false, was_stopped = false;
  double steer_deg = 0;
  const auto bar = MakeProgressBar(o.show_progress, "sim", static_cast<long long>(o.length_m * 10));

  for (long long frame = 0;; ++frame) {
    const double t = frame * dt;
    if (t > max_time) break;
    // The scene at this instant: the camera on the vehicle, on the slope
    // under it, in this stretch's light; the hazards where they are.
    FieldScene scene = field.scene;
    scene.camera.lateral_offset_m = pose.x;
    scene.camera.forward_m = pose.y;
    scene.camera.yaw_deg = pose.yaw_deg;
    scene.camera.pitch_deg += 1.5 * std::sin(2 * kPi * pose.y / 23.0);
    scene.camera.roll_deg += 2.0 * std::sin(2 * kPi * pose.y / 37.0 + 1.0);
    scene.look.brightness *= 1 + 0.15 * std::sin(2 * kPi * pose.y / 31.0);
    scene.look.noise_seed = static_cast<std::uint32_t>(frame);
    std::vector<bool> in_path(field.hazards.size(), false);
    // Close to the path (within half a metre of it sideways, 1.5 m beyond the
    // watched distance): a stop for it is no false stop, though its delay is
    // counted only from its entering the path.
    bool hazard_close = false;
    for (size_t i = 0; i < field.hazards.size(); ++i) {
      const SimHazard& h = field.hazards[i];
      if (started[i] < 0 && pose.y >= h.at_m - 8) started[i] = t;
      if (started[i] < 0) continue;
      const double lateral = HazardLateral(h, t - started[i]);
      if (std::abs(lateral) > 12) continue;  // gone
      const double x = c * h.at_m * h.at_m + lateral;
      scene.objects.push_back({h.kind, x, h.at_m, h.kind == ObjectKind::kVehicle ? 90.0 : 0.0, 0, 1000u + unsigned(i)});
      const double half = h.kind == ObjectKind::kHuman ? 0.25 : 1.2;
      const double ahead = h.at_m - pose.y;
      in_path[i] = std::abs(lateral) < corridor_half + half && ahead > 0 && ahead <= watched_m;
      hazard_close = hazard_close || (std::abs(lateral) < corridor_half + half + 0.5 && ahead > -0.5 && ahead <= watched_m + 1.5);
      if (in_path[i] && entered[i] < 0) entered[i] = t;
    }
    const RenderedField rendered = RenderFieldScene(scene);
    const NavState state = navigator.Update(rendered.image, t);
    const LaneError error = ErrorOf(pose, c);

    // Was the stop called for? A hazard in the path, or the headland ahead.
    const bool stop = state.state == DriveState::kStop;
    const bool any_in_path = std::any_of(in_path.begin(), in_path.end(), [](bool b) { return b; });
    if (stop) {
      const bool hazard_reason =
          state.stop_reason == StopReason::kHumanInPath || state.stop_reason == StopReason::kVehicleInPath;
      for (size_t i = 0; i < field.hazards.size(); ++i)
        if (hazard_reason && in_path[i] && stopped_at[i] < 0) stopped_at[i] = t;
      const bool headland_near = o.length_m - pose.y <= stops.lookahead_m + 1.5;
      const bool justified = (hazard_reason && hazard_close) || (state.stop_reason == StopReason::kEndOfRow && headland_near);
      if (!was_stopped && !justified) ++summary.false_stops;
    }
    was_stopped = stop;

    // The record: the navigator's, with the truth.
    nlohmann::json record = nlohmann::json::parse(ResultRecordJson("sim", frame, state));
    record["sim"] = {{"x_m", pose.x},
                     {"y_m", pose.y},
                     {"yaw_deg", pose.yaw_deg},
                     {"cross_track_m", error.cross_track_m},
                     {"heading_deg", error.heading_deg},
                     {"steer_deg", steer_deg},
                     {"hazard_in_path", any_in_path}};
    if (state.path) {
      std::vector<double> cover;
      for (double v : state.path->vegetation_cover) cover.push_back(std::round(v * 1000) / 1000);
      record["sim"]["path"] = {{"pixels", state.path->corridor_pixels},
                               {"human_pixels", state.path->human_pixels},
                               {"vehicle_pixels", state.path->vehicle_pixels},
                               {"vegetation_cover", cover},
                               {"rows_end", state.path->rows_end}};
    }
    results.WriteLine(record.dump());
    if (video) video->Write(DrawState(state));

    if (stop && state.stop_reason == StopReason::kEndOfRow) break;
    if (pose.y > o.length_m + 3) {  // overran the headland
      ++summary.departures;
      break;
    }
    if (!stop) {
      if (pose.y < o.length_m) {
        driven_m.push_back(pose.y);
        cross_track.push_back(error.cross_track_m);
        heading.push_back(std::abs(error.heading_deg));
      }
      const bool out = std::abs(error.cross_track_m) > free_half;
      if (out && !outside) ++summary.departures;
      outside = out;
      // Steer on the tracked ground lane; coasting, hold the last command
      // (the track's prediction knows nothing of the vehicle's own turning).
      if (state.ground && state.state == DriveState::kFollow) steer_deg = PursuitSteer(*state.ground, o);
      const double step = o.speed_mps * dt;
      const double yaw = pose.yaw_deg * kRad;
      pose.x += step * std::sin(yaw);
      pose.y += step * std::cos(yaw);
      pose.yaw_deg += step / o.wheelbase_m * std::tan(steer_deg * kRad) / kRad;
      summary.distance_m += step;
    }
    if (bar) bar->Update(std::min<long long>(static_cast<long long>(pose.y * 10), static_cast<long long>(o.length_m * 10)));
  }
  if (bar) bar->Finish();

  // The hazards that came into the path; each one's delay from then to its stop.
  for (size_t i = 0; i < field.hazards.size(); ++i) {
    if (entered[i] < 0) continue;
    ++summary.hazards_total;
    if (stopped_at[i] < 0) continue;
    ++summary.hazards_stopped;
    summary.hazards_max_delay_s = std::max(summary.hazards_max_delay_s, stopped_at[i] - entered[i]);
  }
  std::vector<double> off_track(cross_track.size());
  std::transform(cross_track.begin(), cross_track.end(), off_track.begin(), [](double e) { return std::abs(e); });
  summary.cross_track_m = StatsOf(off_track, true);
  summary.heading_deg = StatsOf(heading, false);
  results.Commit();
  if (video) video->Commit();
  WriteCrossTrackPlot(driven_m, cross_track, free_half, (dir / "cross_track.png").string());
  WriteTextAtomic((dir / "summary.json").string(), SummaryJson(summary).dump(2) + "\n");
  return summary;
}

}  // namespace agronav

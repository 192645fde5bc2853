// Closed-loop field simulation: `agronav sim`.
//
// A vehicle (kinematic bicycle model) drives a synthetic field (synth.hpp)
// down one lane. Each frame is rendered from its true pose, the navigator
// (navigator.hpp, with the simulated camera as its calibration) reads it,
// and a pure-pursuit controller steers on the navigator's tracked ground
// lane; a stop brakes the vehicle, which waits until the navigator lets it
// on. The field has straight or curved rows, gaps, weeds, slopes (the
// camera pitches and rolls with the ground), changing light, hazards (people
// walking into the lane, tractors crossing it) and a headland at the end of
// the rows. Everything is a pure function of the seed.
//
//   SimOptions o;  o.output_dir = "sim-out";  o.seed = 3;
//   const SimSummary s = RunSimulation(o);   // s.cross_track.mean, ...
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "agronav/geometry.hpp"
#include "agronav/navigator.hpp"
#include "agronav/tools/synth.hpp"

namespace agronav {

struct SimOptions {
  std::string output_dir = "agronav-sim";
  std::uint32_t seed = 1;
  double length_m = 100;   // of the rows; the headland follows
  double speed_mps = 1.0;
  double fps = 10;         // camera frames per second (the control rate)
  ImageSize size{640, 360};
  double wheelbase_m = 1.2;
  double max_steer_deg = 35;
  double pursuit_m = 1.5;  // pure pursuit: the look-ahead distance along the lane
  int hazards = 2;         // people and tractors entering the lane, spread along the field
  // The navigator: its pipeline, tracking and stops (the camera is the simulated one).
  NavigatorOptions navigator;
  bool write_video = true;
  bool show_progress = true;

  // Throws ConfigError naming the field.
  void Validate() const;
};

struct SimStats {
  double mean = 0, p95 = 0, max = 0;
};

// The keys of summary.json.
struct SimSummary {
  double distance_m = 0;
  SimStats cross_track_m;  // |true cross-track error| over the frames driven in the rows
  SimStats heading_deg;    // |true heading error|
  int departures = 0;      // times the vehicle's centre left the lane's free soil (or overran the headland)
  int false_stops = 0;     // stops with no hazard in or close to the path (0.5 m) and no headland ahead
  int hazards_total = 0;    // hazards that came into the path (the corridor within the stops' lookahead)
  int hazards_stopped = 0;  // of those, the ones the vehicle stopped for while they were in it
  double hazards_max_delay_s = 0;  // from entering the path to the stop, over the stopped ones
};

// One simulated field, seeded: the scene the vehicle drives and its events.
struct SimHazard {
  ObjectKind kind = ObjectKind::kHuman;
  double at_m = 0;        // where along the rows it crosses the lane
  double from_side = 1;   // +1: comes from the right, -1: from the left
  double speed_mps = 1;   // walking or driving across
  double dwell_s = 0;     // stands in the lane this long (people)
};
struct SimField {
  FieldScene scene;  // the field; its camera is the one mounted on the vehicle at the start
  std::vector<SimHazard> hazards;
  double start_offset_m = 0, start_yaw_deg = 0;
};
SimField SampleSimField(const SimOptions& options);

// Drives the field; writes summary.json (SimSummary's keys, nested as
// cross_track_m {mean, p95, max}, heading_deg {mean, p95}, hazards {total,
// stopped, max_delay_s}), results.jsonl (the navigator's records with a
// "sim" object: the true pose and errors), sim.mp4 (the annotated frames)
// and cross_track.png (the true cross-track error over the distance).
SimSummary RunSimulation(const SimOptions& options);

}  // namespace agronav

namespace agronav {

// Reads a simulation config (configs/sim.yaml): the SimOptions keys, and
// `navigator_config:` a navigator YAML (LoadNavigatorOptions; a path relative
// to the config's folder). Unknown keys and wrong types throw ConfigError
// naming the file and the key.
SimOptions LoadSimOptions(const std::string& path);

}  // namespace agronav

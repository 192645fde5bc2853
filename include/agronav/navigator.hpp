// The navigator: what the CLI, the ROS node and any robot program call, one
// frame at a time with its timestamp. It runs the pipeline (pipeline.hpp) on
// the frame and tracks the lane's steering over time (lane_tracker.hpp):
//
//   agronav::Navigator navigator(agronav::LoadNavigatorOptions("configs/run.yaml"));
//   const agronav::NavState s = navigator.Update(frame_bgr, t_seconds);
//   if (s.tracked.steering) steer(s.tracked.steering->offset);
//
// With tracking off, the state is the frame's own lane: tracking when it has
// one, searching when not (today's per-frame behaviour).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "agronav/ground_steering.hpp"
#include "agronav/lane_tracker.hpp"
#include "agronav/pipeline.hpp"

namespace agronav {

// auto: track the frames of a stream (video, camera); each still image
// (a file, a directory of photos) on its own.
enum class Tracking { kAuto, kOn, kOff };
std::string ToString(Tracking tracking);          // "auto" | "on" | "off"
Tracking ParseTracking(const std::string& name);  // throws ConfigError

struct NavigatorOptions {
  PipelineOptions pipeline;
  Tracking tracking = Tracking::kAuto;
  LaneTrackerOptions tracker;
  // With a calibrated camera, each frame's lane also in metres and degrees
  // on the ground (ground_steering.hpp).
  std::optional<CameraCalibration> camera;
  void Validate() const;
};

// Reads the pipeline's keys (LoadPipelineOptions), a `tracking:` section
// (mode: auto|on|off, and the tracker's fields) and, when present, a
// `camera:` section (width, height, fx, fy, cx, cy, distortion, height_m,
// pitch_deg, roll_deg); unknown keys and wrong types throw ConfigError naming
// the file and the key.
NavigatorOptions LoadNavigatorOptions(const std::string& path);

struct NavState {
  double timestamp_s = 0;
  FrameResult frame;        // the frame's own result (its lane is measured on it alone)
  TrackedSteering tracked;  // the steering to follow
  std::optional<GroundSteering> ground;  // the frame's lane on the ground (a calibrated camera)
};

// Thread-safe as its pipeline for Process, but Update changes the track:
// one navigator per camera, updated in frame order (not thread-safe).
class Navigator {
 public:
  // Validates the options and loads the models; throws ConfigError, InputError.
  explicit Navigator(NavigatorOptions options);

  // frame: 8-bit BGR; timestamp_s strictly increasing while tracking
  // (InputError otherwise).
  NavState Update(const cv::Mat& frame_bgr, double timestamp_s);
  // A still image: its own lane, nothing carried over or kept.
  NavState Still(const cv::Mat& frame_bgr);
  // Forgets the track (e.g. at the end of a row, or when the stream restarts).
  void Reset() { tracker_.Reset(); }

  bool tracking() const { return options_.tracking != Tracking::kOff; }
  const NavigatorOptions& options() const { return options_; }
  const Pipeline& pipeline() const { return pipeline_; }

 private:
  std::optional<GroundSteering> Ground(const FrameResult& frame) const;

  NavigatorOptions options_;
  Pipeline pipeline_;
  LaneTracker tracker_;
};

}  // namespace agronav

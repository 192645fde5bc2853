// The navigator: what the CLI, the ROS node and any robot program call, one
// frame at a time with its timestamp. It runs the pipeline (pipeline.hpp) on
// the frame, tracks the lane's steering over time (lane_tracker.hpp; on the
// ground as well with a calibrated camera) and decides when to stop
// (stops.hpp):
//
//   agronav::Navigator navigator(agronav::LoadNavigatorOptions("configs/run.yaml"));
//   const agronav::NavState s = navigator.Update(frame_bgr, t_seconds);
//   if (s.state == agronav::DriveState::kStop) brake(agronav::ToString(*s.stop_reason));
//   else steer(s.tracked.steering->offset);
//
// With tracking off, the state is the frame's own lane: follow when it has
// one, stop ("lane lost") when not (the per-frame behaviour).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "agronav/ground_steering.hpp"
#include "agronav/lane_tracker.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/stops.hpp"

namespace agronav {

// auto: track the frames of a stream (video, camera); each still image
// (a file, a directory of photos) on its own.
enum class Tracking { kAuto, kOn, kOff };
std::string ToString(Tracking tracking);          // "auto" | "on" | "off"
Tracking ParseTracking(const std::string& name);  // throws ConfigError

struct NavigatorOptions {
  PipelineOptions pipeline;
  Tracking tracking = Tracking::kAuto;
  LaneTrackerOptions tracker;  // image terms: offset as a share of the width
  // With a calibrated camera, the lane is also tracked on the ground
  // (cross-track error in metres, heading in degrees: ground_steering.hpp)
  // by a filter of its own, and the stops look ahead in metres.
  std::optional<CameraCalibration> camera;
  LaneTrackerOptions ground_tracker = GroundTrackerDefaults();
  StopOptions stops;
  void Validate() const;

  // The ground filter's defaults: a frame's cross-track error is good to
  // about 3 cm, and a vehicle's lateral acceleration about 0.3 m/s^2.
  static LaneTrackerOptions GroundTrackerDefaults();
};

// Reads the pipeline's keys (LoadPipelineOptions), a `tracking:` section
// (mode: auto|on|off, and the tracker's fields) and, when present, a
// `camera:` section (width, height, fx, fy, cx, cy, distortion, height_m,
// pitch_deg, roll_deg), a `tracking.ground:` section (the ground filter) and a
// `stops:` section (StopOptions' fields); unknown keys and wrong types throw
// ConfigError naming the file and the key.
NavigatorOptions LoadNavigatorOptions(const std::string& path);
// The same from YAML text (a file's, merged with a robot's parameters, say);
// `origin` names it in the errors.
NavigatorOptions ParseNavigatorOptions(const std::string& yaml, const std::string& origin);

// What the vehicle should do: follow the tracked lane, coast on its
// prediction (a short dropout), or stop (stop_reason says why).
enum class DriveState { kFollow, kCoast, kStop };
std::string ToString(DriveState state);  // "follow" | "coast" | "stop"

struct NavState {
  double timestamp_s = 0;
  FrameResult frame;        // the frame's own result (its lane is measured on it alone)
  TrackedSteering tracked;  // the steering to follow, in image terms
  // The tracked lane on the ground (a calibrated camera; the frame's own
  // with tracking off): offset_m is the cross-track error.
  std::optional<GroundSteering> ground;
  DriveState state = DriveState::kStop;
  std::optional<StopReason> stop_reason;  // set exactly when state is kStop
  std::optional<PathCorridor> corridor;   // the path the stops read (the last lane's while coasting)
  std::optional<PathObservation> path;    // what the segmentation showed in it
  // Rows the frame's lane spanned that its lines missed: a lane about k
  // times the track's width was cut into k (lane.hpp SplitLane) and
  // frame.lane is the cut nearest the track (k - 1 here; 0: not cut).
  int missed_rows = 0;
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
  // A still image: its own lane and path, nothing carried over or kept.
  NavState Still(const cv::Mat& frame_bgr);
  // No frame arrived by timestamp_s (a live camera stalled): a stop with
  // reason "no frames"; the track coasts and is lost as without a lane.
  NavState Missing(double timestamp_s);
  // Forgets the track, the hazards and the end of the row (e.g. after the
  // turn into the next row, or when the stream restarts).
  void Reset();

  bool tracking() const { return options_.tracking != Tracking::kOff; }
  const NavigatorOptions& options() const { return options_; }
  const Pipeline& pipeline() const { return pipeline_; }

 private:
  // A lane that spans rows missed by its lines (the tracker knows the
  // field's lane width): frame.lane becomes the cut the track follows.
  void CutAtTheTracksWidth(double timestamp_s, NavState& s) const;
  // A frame whose lane is the neighbour of the last one followed while the
  // camera is still near that one (it sways over a row): frame.lane becomes
  // the last one's (LaneTrackerOptions::lane_margin).
  void KeepToTheLastLane(NavState& s) const;
  std::optional<GroundSteering> FrameGround(const FrameResult& frame) const;
  // The ground track, fed the frames the image track took (state `image`).
  std::optional<GroundSteering> TrackGround(double timestamp_s, const FrameResult& frame, TrackState image);
  // The corridor and what the frame shows in it; `lane`: the lane it runs along.
  void ObservePath(const std::optional<LaneBoundaries>& lane, NavState& s) const;
  void Decide(NavState& s, std::optional<StopReason> stop) const;

  NavigatorOptions options_;
  Pipeline pipeline_;
  LaneTracker tracker_, ground_tracker_;
  StopMonitor stops_;
  std::optional<LaneBoundaries> last_lane_;  // the last frame lane the track accepted
};

}  // namespace agronav

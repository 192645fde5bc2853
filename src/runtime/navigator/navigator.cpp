#include "agronav/navigator.hpp"

#include "agronav/error.hpp"

namespace agronav {
namespace {

// The frame's own lane as a track state.
TrackedSteering Untracked(const LaneEstimate& lane) {
  TrackedSteering s;
  s.state = lane.steering ? TrackState::kTracking : TrackState::kSearching;
  s.reason = lane.steering ? "" : lane.reason;
  s.steering = lane.steering;
  return s;
}

}  // namespace

std::string ToString(Tracking tracking) {
  switch (tracking) {
    case Tracking::kAuto: return "auto";
    case Tracking::kOn: return "on";
    case Tracking::kOff: return "off";
  }
  return "?";
}

Tracking ParseTracking(const std::string& name) {
  if (name == "auto") return Tracking::kAuto;
  if (name == "on") return Tracking::kOn;
  if (name == "off") return Tracking::kOff;
  throw ConfigError("tracking = '" + name + "': must be auto, on or off");
}

void NavigatorOptions::Validate() const {
  pipeline.Validate();
  tracker.Validate();
  if (camera) camera->Validate();
}

Navigator::Navigator(NavigatorOptions options)
    : options_((options.Validate(), std::move(options))), pipeline_(options_.pipeline), tracker_(options_.tracker) {}

NavState Navigator::Update(const cv::Mat& frame_bgr, double timestamp_s) {
  NavState s;
  s.timestamp_s = timestamp_s;
  s.frame = pipeline_.Process(frame_bgr);
  s.tracked = tracking() ? tracker_.Update(timestamp_s, s.frame.lane.steering) : Untracked(s.frame.lane);
  s.ground = Ground(s.frame);
  return s;
}

NavState Navigator::Still(const cv::Mat& frame_bgr) {
  NavState s;
  s.frame = pipeline_.Process(frame_bgr);
  s.tracked = Untracked(s.frame.lane);
  s.ground = Ground(s.frame);
  return s;
}

std::optional<GroundSteering> Navigator::Ground(const FrameResult& frame) const {
  if (!options_.camera || frame.lane.status != LaneStatus::kOk) return std::nullopt;
  return GroundSteeringFrom(frame.lane.centerline, frame.size, *options_.camera);
}

}  // namespace agronav

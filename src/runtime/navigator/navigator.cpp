#include "agronav/navigator.hpp"

#include <cmath>

#include "agronav/error.hpp"
#include "agronav/structure_rows.hpp"

namespace agronav {
namespace {

// Lanes of one kind share a width (the tracker learns each apart): the line
// kind's, but rows read in the ground's structure (crests, furrows) are a
// kind of their own, placed less exactly than the network's.
std::string WidthKind(const FrameResult& frame) {
  return frame.line_source == kStructureLineSource ? kStructureLineSource : frame.line_kind;
}

// The frame's lane becomes `lane` (one the navigator chose among the frame's),
// with its centerline and steering.
void TakeLane(LaneEstimate& estimate, const LaneBoundaries& lane, const Steering& steering, ImageSize size,
              const LaneOptions& options) {
  estimate.lane = lane;
  estimate.centerline = CenterlineFrom(lane, size, options);
  estimate.steering = steering;
}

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

std::string ToString(DriveState state) {
  switch (state) {
    case DriveState::kFollow: return "follow";
    case DriveState::kCoast: return "coast";
    case DriveState::kStop: return "stop";
  }
  return "?";
}

LaneTrackerOptions NavigatorOptions::GroundTrackerDefaults() {
  LaneTrackerOptions o;
  o.offset_noise = 0.03;
  o.offset_acceleration = 0.3;
  return o;
}

void NavigatorOptions::Validate() const {
  pipeline.Validate();
  tracker.Validate();
  if (camera) camera->Validate();
  ground_tracker.Validate();
  stops.Validate();
}

Navigator::Navigator(NavigatorOptions options)
    : options_((options.Validate(), std::move(options))),
      pipeline_(options_.pipeline),
      tracker_(options_.tracker),
      ground_tracker_(options_.ground_tracker),
      stops_(options_.stops) {}

void Navigator::Reset() {
  tracker_.Reset();
  ground_tracker_.Reset();
  stops_.Reset();
  last_lane_.reset();
}

NavState Navigator::Update(const cv::Mat& frame_bgr, double timestamp_s) {
  NavState s;
  s.timestamp_s = timestamp_s;
  s.frame = pipeline_.Process(frame_bgr);
  if (!tracking()) {
    s.tracked = Untracked(s.frame.lane);
    s.ground = FrameGround(s.frame);
    ObservePath(s.frame.lane.lane, s);
  } else {
    CutAtTheTracksWidth(timestamp_s, s);
    KeepToTheLastLane(s);
    const double width = s.frame.lane.lane ? LaneWidth(*s.frame.lane.lane, s.frame.size) : 0;
    s.tracked = tracker_.Update(timestamp_s, s.frame.lane.steering, width, WidthKind(s.frame));
    // The track took this frame's lane: the path follows it; coasting, the
    // last lane it took stands in.
    const bool accepted = s.tracked.state == TrackState::kTracking;
    if (accepted) last_lane_ = s.frame.lane.lane;
    s.ground = TrackGround(timestamp_s, s.frame, s.tracked.state);
    ObservePath(accepted ? s.frame.lane.lane : s.tracked.state == TrackState::kCoasting ? last_lane_ : std::nullopt, s);
  }
  const bool lane_lost = s.tracked.state == TrackState::kSearching || s.tracked.state == TrackState::kLost;
  Decide(s, stops_.Update(timestamp_s, s.path, lane_lost));
  return s;
}

NavState Navigator::Still(const cv::Mat& frame_bgr) {
  NavState s;
  s.frame = pipeline_.Process(frame_bgr);
  s.tracked = Untracked(s.frame.lane);
  s.ground = FrameGround(s.frame);
  ObservePath(s.frame.lane.lane, s);
  // One frame is all there is: what it shows decides.
  StopOptions alone = options_.stops;
  alone.hazard_frames = alone.row_end_frames = 1;
  Decide(s, StopMonitor(alone).Update(0, s.path, s.tracked.state != TrackState::kTracking));
  return s;
}

NavState Navigator::Missing(double timestamp_s) {
  NavState s;
  s.timestamp_s = timestamp_s;
  s.frame.method = pipeline_.options().method;
  s.frame.lane.reason = "no frame";
  if (tracking()) {
    s.tracked = tracker_.Update(timestamp_s, std::nullopt);
    s.ground = TrackGround(timestamp_s, s.frame, s.tracked.state);
  } else {
    s.tracked = Untracked(s.frame.lane);
  }
  Decide(s, StopReason::kNoFrames);
  return s;
}

// A lane about k (>= 2) times the track's width (of lanes between lines of
// its kind: rows' centres or their edges) spans k - 1 rows that the
// lines missed; a vehicle that stops for it sees the same miss in every
// frame (the tracker refuses such a lane). Cut into k lanes, the one nearest
// the track's prediction (without a track: nearest the image's centre, where
// the vehicle is) is the frame's lane.
void Navigator::CutAtTheTracksWidth(double timestamp_s, NavState& s) const {
  LaneEstimate& estimate = s.frame.lane;
  const std::string kind = WidthKind(s.frame);
  const std::optional<double> track_width = tracker_.KnownWidth(kind);
  if (!track_width || !estimate.lane) return;
  const double width = LaneWidth(*estimate.lane, s.frame.size);
  const long parts = std::lround(width / *track_width);
  if (parts < 2 || std::abs(width - parts * *track_width) > tracker_.options().WidthToleranceOf(kind) * *track_width) return;
  const LaneOptions& options = options_.pipeline.lane;
  std::optional<LaneBoundaries> nearest;
  Steering steering;
  double distance = 0;
  for (const LaneBoundaries& cut : SplitLane(*estimate.lane, s.frame.size, static_cast<int>(parts))) {
    const Steering candidate = SteeringFrom(cut, s.frame.size, options);
    const std::optional<double> innovation = tracker_.InnovationSquared(timestamp_s, candidate);
    const double d = innovation ? *innovation : std::abs(candidate.offset);
    if (!nearest || d < distance) {
      nearest = cut;
      steering = candidate;
      distance = d;
    }
  }
  if (!nearest) return;
  TakeLane(estimate, *nearest, steering, s.frame.size, options);
  s.missed_rows = static_cast<int>(parts) - 1;
}

// Rows that repeat across a field make a lane between every two of them;
// the frame's lane is the one around the image's bottom centre, which flips
// from side to side of a row when the camera rides above it and sways (the
// bare-ridge video: a ridge under the camera, a lane either side of it,
// frame by frame). The lane last followed is kept while the bottom centre
// stays within it or lane_margin of its width beyond either side: of the
// frame's lanes (two of its own neighbouring lines each, nothing invented),
// the one whose centre at the bottom lies nearest the last lane's, within
// half a lane of it (a neighbour's lies a lane away). Measured against the last lane, not the track's prediction,
// so the kept lane cannot run away with the filter's rate; beyond the
// margin the frame's own lane stands.
void Navigator::KeepToTheLastLane(NavState& s) const {
  LaneEstimate& estimate = s.frame.lane;
  if (!last_lane_ || !estimate.lane || options_.tracker.lane_margin <= 0) return;
  const double bottom = s.frame.size.height - 1.0;
  const auto last_left = XAtRow(last_lane_->left, bottom), last_right = XAtRow(last_lane_->right, bottom);
  if (!last_left || !last_right) return;
  const double last_centre = 0.5 * (*last_left + *last_right), last_width = *last_right - *last_left;
  // A neighbour's centre is a lane's width away; the same lane's within half of one.
  auto centre_distance = [&](const LaneBoundaries& lane) {
    return std::abs(0.5 * (*XAtRow(lane.left, bottom) + *XAtRow(lane.right, bottom)) - last_centre);
  };
  if (centre_distance(*estimate.lane) < last_width / 2) return;  // the frame's lane is the last one
  const LaneOptions& options = options_.pipeline.lane;
  std::optional<LaneBoundaries> kept;
  double distance = last_width / 2;
  for (const LaneBoundaries& lane : NeighbouringLanes(s.frame.lines, s.frame.size, options))
    if (const double d = centre_distance(lane); d < distance) kept = lane, distance = d;
  if (!kept) return;
  const double centre = s.frame.size.width / 2.0, left = *XAtRow(kept->left, bottom), right = *XAtRow(kept->right, bottom);
  // The margin of the last lane's width: the kept lane's own jitters with its lines.
  const double margin = options_.tracker.lane_margin * last_width;
  if (centre < left - margin || centre > right + margin) return;
  TakeLane(estimate, *kept, SteeringFrom(*kept, s.frame.size, options), s.frame.size, options);
}

std::optional<GroundSteering> Navigator::FrameGround(const FrameResult& frame) const {
  if (!options_.camera || frame.lane.status != LaneStatus::kOk) return std::nullopt;
  return GroundSteeringFrom(frame.lane.centerline, frame.size, *options_.camera);
}

std::optional<GroundSteering> Navigator::TrackGround(double timestamp_s, const FrameResult& frame, TrackState image) {
  if (!options_.camera) return std::nullopt;
  if (image == TrackState::kSearching || image == TrackState::kLost) {
    ground_tracker_.Reset();
    return std::nullopt;
  }
  // Only the frames the image track took: one gate decides what is an outlier.
  std::optional<Steering> measured;
  if (image == TrackState::kTracking)
    if (const auto g = FrameGround(frame)) measured = Steering{0, g->offset_m, g->heading_deg};
  const TrackedSteering t = ground_tracker_.Update(timestamp_s, measured);
  if (!t.steering) return std::nullopt;
  return GroundSteering{t.steering->offset, t.steering->heading_deg};
}

void Navigator::ObservePath(const std::optional<LaneBoundaries>& lane, NavState& s) const {
  if (!lane || s.frame.labels.empty()) return;
  s.corridor = CorridorOf(*lane, s.frame.size, options_.stops, options_.camera ? &*options_.camera : nullptr);
  if (s.corridor) s.path = agronav::ObservePath(s.frame.labels, *s.corridor, options_.stops);
}

void Navigator::Decide(NavState& s, std::optional<StopReason> stop) const {
  s.stop_reason = stop;
  s.state = stop ? DriveState::kStop
                 : s.tracked.state == TrackState::kCoasting ? DriveState::kCoast : DriveState::kFollow;
}

}  // namespace agronav

// The lane's steering tracked over time, for a controller to follow.
//
// A frame's lane (lane.hpp) is measured alone: its offset and heading jump
// with every noisy detection, and a missed frame is no lane at all. The
// tracker runs a constant-velocity Kalman filter over (offset, heading),
// each with its rate: measurements far from the prediction (the normalized
// innovation beyond a chi-square gate) are rejected as outliers, dropouts are
// coasted through on the prediction for a bounded time, and a new lane that
// several frames agree on replaces the track (re-acquisition).
//
// The lane's width (at the bottom row) is the field's row spacing seen by
// the camera: it does not jump. A frame whose lane is much wider or narrower
// than the track's is another lane (a missed row makes a lane two rows wide,
// whose centre is a row and whose heading is that row's), an outlier that
// cannot start a new track while the old one coasts; after a loss, a lane
// as wide as the last track's starts again at once, a narrower or somewhat
// wider one only once several frames agree on it, and one about twice as
// wide or more (a row missed) never, until Reset. (The navigator cuts such
// a lane at the track's width first: KnownWidth, InnovationSquared.)
//
//   LaneTracker tracker;
//   for (each frame) {
//     const TrackedSteering s = tracker.Update(t_seconds, result.lane.steering,
//                                              result.lane.lane ? LaneWidth(*result.lane.lane, size) : 0);
//     if (s.steering) steer(s.steering->offset);  // kTracking or kCoasting
//   }
//
// The units are the measurement's: image terms (offset as a fraction of the
// width, heading in degrees); the same filter serves ground terms (metres).
// No torch here.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "agronav/lane.hpp"
#include "agronav/structure_rows.hpp"

namespace agronav {

struct LaneTrackerOptions {
  // Standard deviations of one frame's measurement: offset (its units) and
  // heading (degrees).
  double offset_noise = 0.02;
  double heading_noise_deg = 2.0;
  // How fast the true lane may change: the standard deviation of its
  // acceleration, per second squared (white-noise acceleration model).
  double offset_acceleration = 0.2;
  double heading_acceleration_deg = 20.0;
  // A measurement whose squared normalized innovation (2 degrees of freedom)
  // exceeds this is an outlier: 13.8 rejects 1 in 1000 good ones.
  double gate = 13.8;
  // Through dropouts and outliers the prediction stands in for this long
  // (seconds); then the lane is lost.
  double coast_s = 0.5;
  // This many consecutive outliers that agree with each other (within the
  // gate, measured against the first of them) start a new track.
  int reacquire_frames = 3;
  // A lane whose width differs from the track's by more than this share of
  // it is another lane, once the track's width is known (reacquire_frames
  // lanes went into it: one frame's lane may be a wrong one). 0: the width
  // is not checked.
  double width_tolerance = 0.3;
  // Per width kind (Update's width_kind), a tolerance other than
  // width_tolerance: lanes between rows read in the ground's structure
  // ("structure": crests and furrows, whose lines sit to a few hundredths of
  // the width; on the bare-ridge video one lane's width varies by a third
  // from frame to frame, a missed row still doubles it).
  std::map<std::string, double> kind_width_tolerance = {{kStructureLineSource, 0.45}};
  double WidthToleranceOf(const std::string& width_kind) const;
  // Lane hysteresis (the navigator's, which sees the lines): the lane last
  // followed is kept while the image's bottom centre lies within it or this
  // share of its width beyond either side, so that a camera swaying over a
  // row does not flip between the lanes either side of it. 0: off. [0, 1].
  double lane_margin = 0.1;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

enum class TrackState {
  kSearching,  // no lane yet
  kTracking,   // this frame's measurement updated the track
  kCoasting,   // no usable measurement: the prediction, for at most coast_s
  kLost,       // no usable measurement for longer than coast_s
};
std::string ToString(TrackState state);  // "searching" | "tracking" | "coasting" | "lost"

struct TrackedSteering {
  TrackState state = TrackState::kSearching;
  std::string reason;                 // why there is no usable measurement; empty when tracking
  std::optional<Steering> steering;   // the filtered offset and heading; none when searching or lost
  double offset_std = 0;              // their standard deviations (0 without steering)
  double heading_std_deg = 0;
  // How much the steering can be trusted, in [0, 1]: 1 while the track's
  // offset is known to a frame's measurement noise or better, falling as it
  // coasts (noise / standard deviation); 0 without steering.
  double confidence = 0;
  double offset_rate = 0;             // per second
  double heading_rate_deg = 0;
};

// Not thread-safe: one tracker per camera, updated in frame order.
class LaneTracker {
 public:
  explicit LaneTracker(LaneTrackerOptions options = {});

  // timestamp_s: strictly increasing (throws InputError otherwise);
  // measurement: the frame's steering, nothing for a frame without a lane;
  // lane_width: its lane's width in any fixed unit (LaneWidth), 0 when not
  // measured (the width check is then skipped for this frame).
  // offset_px of the result is the measurement's offset_px scaled as its offset.
  // width_kind: lanes of one kind share a width (e.g. the line kind: a lane
  // between row centres is wider than one between the rows' edges); the
  // width of each kind is learned and checked apart.
  TrackedSteering Update(double timestamp_s, const std::optional<Steering>& measurement, double lane_width = 0,
                         const std::string& width_kind = "");

  // Forgets the track (e.g. at the end of a row, before turning into the next).
  void Reset();

  // The width of the track's lanes of this kind, once known (see Update); else nothing.
  std::optional<double> KnownWidth(const std::string& width_kind = "") const;
  // How far `measurement` at timestamp_s lies from the track's prediction:
  // its squared normalized innovation (Update's gate); nothing without a
  // track (searching or lost). Changes nothing.
  std::optional<double> InnovationSquared(double timestamp_s, const Steering& measurement) const;

  const LaneTrackerOptions& options() const { return options_; }

 private:
  // One tracked quantity: value and rate, their 2x2 covariance.
  struct Axis {
    double value = 0, rate = 0;
    double p00 = 0, p01 = 0, p11 = 0;
    void Start(double measured, double noise, double rate_std);
    void Predict(double dt, double acceleration);
    double InnovationSquared(double measured, double noise) const;  // normalized
    void Correct(double measured, double noise);
  };

  TrackedSteering Output(TrackState state, std::string reason) const;
  // The squared normalized innovation of `measurement` against predicted
  // axes: what the gate compares.
  double Innovation(const Axis& offset, const Axis& heading, const Steering& measurement) const;
  bool Agrees(const Steering& a, const Steering& b) const;
  // The accepted lanes' width of one kind: their mean, then smoothed.
  struct Width {
    double tolerance = 0;  // the kind's (LaneTrackerOptions::WidthToleranceOf)
    double width = 0;  // 0 while unmeasured
    int frames = 0;    // the lanes that went into it (counted up to reacquire_frames)
  };
  static bool WidthAgrees(double tolerance, double track_width, double lane_width);
  bool WidthKnown(const Width& w) const { return w.frames >= options_.reacquire_frames; }
  // A lane of the track's width, or any while that is not known yet.
  bool TrackWidthAgrees(const Width& w, double lane_width) const {
    return !WidthKnown(w) || WidthAgrees(w.tolerance, w.width, lane_width);
  }
  void AddWidth(Width& w, double lane_width);  // an accepted lane's
  // Counts a measurement towards a new track: whether reacquire_frames
  // consecutive ones now agree (offset, heading and width).
  bool Confirms(const Steering& measurement, double lane_width, double width_tolerance);
  std::string AnotherLane(const Width& w, double lane_width) const;  // the reason for refusing it

  LaneTrackerOptions options_;
  bool tracking_ = false;
  bool ever_tracked_ = false;
  bool started_ = false;
  double last_time_ = 0;
  double last_accepted_ = 0;
  double pixels_per_offset_ = 0;  // offset_px / offset of the last measurement
  Axis offset_, heading_;
  std::map<std::string, Width> widths_;  // by width_kind
  std::optional<Steering> candidate_;  // the first of the outliers that agree
  double candidate_width_ = 0;
  int candidate_count_ = 0;
};

}  // namespace agronav

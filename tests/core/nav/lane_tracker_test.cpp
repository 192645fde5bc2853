// The lane tracker on sequences with a known truth: noise is smoothed, a
// ramp is followed without lag, outliers are rejected, dropouts coasted
// through for coast_s and no longer, and a new lane is taken after
// reacquire_frames agreeing frames.
#include "agronav/lane_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace agronav {
namespace {

Steering Measured(double offset, double heading_deg) {
  Steering s;
  s.offset = offset;
  s.offset_px = offset * 640;
  s.heading_deg = heading_deg;
  return s;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Median |x(t) - x(t-1)| of a series.
double Jitter(const std::vector<double>& x) {
  std::vector<double> d;
  for (size_t i = 1; i < x.size(); ++i) d.push_back(std::abs(x[i] - x[i - 1]));
  return Median(d);
}

TEST(LaneTracker, SmoothsTheNoiseOfAStillLane) {
  std::mt19937 rng(3);
  std::normal_distribution<double> offset_noise(0, 0.02), heading_noise(0, 2);
  LaneTracker tracker;
  std::vector<double> raw, tracked;
  for (int i = 0; i < 200; ++i) {
    const Steering m = Measured(0.1 + offset_noise(rng), 3 + heading_noise(rng));
    const TrackedSteering s = tracker.Update(i * 0.1, m);
    ASSERT_EQ(s.state, TrackState::kTracking) << i;
    raw.push_back(m.offset);
    tracked.push_back(s.steering->offset);
  }
  EXPECT_LT(Jitter(tracked), Jitter(raw) / 3);
  const TrackedSteering last = tracker.Update(20.0, Measured(0.1, 3));
  EXPECT_NEAR(last.steering->offset, 0.1, 0.01);
  EXPECT_NEAR(last.steering->heading_deg, 3, 1.0);
  EXPECT_NEAR(last.steering->offset_px, last.steering->offset * 640, 1e-9);
  EXPECT_GT(last.offset_std, 0);
  EXPECT_LT(last.offset_std, 0.02);  // tighter than one measurement
}

TEST(LaneTracker, FollowsARampWithoutLag) {
  LaneTracker tracker;
  TrackedSteering s;
  // The vehicle drifts across the lane at 0.05 widths a second, turning at 2 deg/s.
  for (int i = 0; i <= 100; ++i) s = tracker.Update(i * 0.1, Measured(-0.2 + 0.005 * i, -5 + 0.2 * i));
  EXPECT_NEAR(s.steering->offset, 0.3, 0.005);
  EXPECT_NEAR(s.steering->heading_deg, 15, 0.5);
  EXPECT_NEAR(s.offset_rate, 0.05, 0.01);
  EXPECT_NEAR(s.heading_rate_deg, 2, 0.3);
}

TEST(LaneTracker, RejectsAnOutlierAndKeepsTheTrack) {
  LaneTracker tracker;
  for (int i = 0; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.05, 0));
  const TrackedSteering outlier = tracker.Update(2.0, Measured(0.45, 20));  // a weed row mistaken for the lane
  EXPECT_EQ(outlier.state, TrackState::kCoasting);
  EXPECT_THAT(outlier.reason, ::testing::HasSubstr("outlier"));
  EXPECT_NEAR(outlier.steering->offset, 0.05, 0.005);
  const TrackedSteering next = tracker.Update(2.1, Measured(0.05, 0));
  EXPECT_EQ(next.state, TrackState::kTracking);
  EXPECT_NEAR(next.steering->offset, 0.05, 0.005);
}

TEST(LaneTracker, CoastsThroughShortDropoutsAndLosesTheLaneAfterCoastS) {
  LaneTrackerOptions options;
  options.coast_s = 0.45;  // off the 0.1 s frame grid
  LaneTracker tracker(options);
  for (int i = 0; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.1 + 0.01 * i, 0));  // moving at 0.1/s
  // 0.3 s without a lane: the prediction carries on at the tracked rate.
  for (int i = 20; i < 23; ++i) {
    const TrackedSteering s = tracker.Update(i * 0.1, std::nullopt);
    EXPECT_EQ(s.state, TrackState::kCoasting) << i;
    EXPECT_NEAR(s.steering->offset, 0.1 + 0.01 * i, 0.01) << i;
  }
  EXPECT_EQ(tracker.Update(2.3, Measured(0.33, 0)).state, TrackState::kTracking);
  // Longer than coast_s: lost, with no steering to follow, until a lane comes back.
  int coasted = 0;
  TrackedSteering s;
  for (int i = 24; i <= 30 && s.state != TrackState::kLost; ++i) {
    s = tracker.Update(i * 0.1, std::nullopt);
    if (s.state == TrackState::kCoasting) ++coasted;
  }
  EXPECT_EQ(coasted, 4);  // 0.1 .. 0.4 s after the last lane; lost at 0.5 s
  EXPECT_EQ(s.state, TrackState::kLost);
  EXPECT_FALSE(s.steering.has_value());
  EXPECT_THAT(s.reason, ::testing::HasSubstr("coast_s"));
  EXPECT_EQ(tracker.Update(3.1, std::nullopt).state, TrackState::kLost);
  const TrackedSteering back = tracker.Update(3.2, Measured(-0.1, 4));
  EXPECT_EQ(back.state, TrackState::kTracking);
  EXPECT_DOUBLE_EQ(back.steering->offset, -0.1);
}

TEST(LaneTracker, TakesANewLaneThatSeveralFramesAgreeOn) {
  LaneTrackerOptions options;
  options.reacquire_frames = 3;
  LaneTracker tracker(options);
  for (int i = 0; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.0, 0));
  // The detector moves to the next lane over: two frames are outliers, the third starts the new track.
  EXPECT_EQ(tracker.Update(2.0, Measured(0.5, 1)).state, TrackState::kCoasting);
  EXPECT_EQ(tracker.Update(2.1, Measured(0.51, 1)).state, TrackState::kCoasting);
  const TrackedSteering third = tracker.Update(2.2, Measured(0.5, 1));
  EXPECT_EQ(third.state, TrackState::kTracking);
  EXPECT_NEAR(third.steering->offset, 0.5, 1e-9);
  // Outliers that disagree with each other never replace the track.
  for (int i = 0; i < 4; ++i) tracker.Update(2.3 + 0.1 * i, Measured(0.5, 1));
  const TrackedSteering a = tracker.Update(2.8, Measured(-0.3, 0));
  const TrackedSteering b = tracker.Update(2.9, Measured(0.9, 0));
  EXPECT_EQ(a.state, TrackState::kCoasting);
  EXPECT_EQ(b.state, TrackState::kCoasting);
  EXPECT_NEAR(b.steering->offset, 0.5, 0.01);
}

// A closed-loop drive's failure (agronav sim, seed 1): the detector missed
// the lane's left row for half a second and bracketed the bottom centre by
// the rows on either side of it, a lane twice as wide whose centre is the
// missed row and whose heading is that row's. Those frames agree with each
// other, so without the width they replaced the track.
TEST(LaneTracker, ALaneOfAnotherWidthIsNeverTakenForTheTrack) {
  LaneTracker tracker;
  for (int i = 0; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.0, -1.5), 0.30);
  for (int i = 0; i < 5; ++i) {
    const TrackedSteering s = tracker.Update(2.0 + 0.1 * i, Measured(-0.15, 14), 0.60);
    ASSERT_EQ(s.state, TrackState::kCoasting) << i;
    EXPECT_THAT(s.reason, ::testing::HasSubstr("another lane"));
    EXPECT_NEAR(s.steering->offset, 0.0, 0.01);
  }
  const TrackedSteering back = tracker.Update(2.5, Measured(0.005, -1.0), 0.29);
  EXPECT_EQ(back.state, TrackState::kTracking);
  EXPECT_NEAR(back.steering->offset, 0.0, 0.01);

  // The same frames without their width: three agreeing ones take over.
  LaneTracker blind;
  for (int i = 0; i < 20; ++i) blind.Update(i * 0.1, Measured(0.0, -1.5));
  TrackedSteering s;
  for (int i = 0; i < 3; ++i) s = blind.Update(2.0 + 0.1 * i, Measured(-0.15, 14));
  EXPECT_EQ(s.state, TrackState::kTracking);
  EXPECT_NEAR(s.steering->offset, -0.15, 1e-9);
}

TEST(LaneTracker, ANewLaneOfTheTracksWidthIsTakenAndAfterALossOneOfAnotherWidthOnlyConfirmed) {
  LaneTracker tracker;
  for (int i = 0; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.0, 0), 0.30);
  // The neighbouring lane, as wide (within 30%): re-acquired after three frames.
  tracker.Update(2.0, Measured(0.5, 1), 0.33);
  tracker.Update(2.1, Measured(0.5, 1), 0.33);
  EXPECT_EQ(tracker.Update(2.2, Measured(0.5, 1), 0.33).state, TrackState::kTracking);
  // Lost (no lane for longer than coast_s): a lane as wide as the last
  // track's starts again at once ...
  for (int i = 0; i < 7; ++i) tracker.Update(2.3 + 0.1 * i, std::nullopt);
  EXPECT_EQ(tracker.Update(3.0, std::nullopt).state, TrackState::kLost);
  EXPECT_EQ(tracker.Update(3.1, Measured(0.1, 0), 0.31).state, TrackState::kTracking);
  // ... one twice as wide (a row missed) never, however many frames show
  // it (a stopped vehicle sees the same miss in each) ...
  for (int i = 0; i < 6; ++i) tracker.Update(3.2 + 0.1 * i, std::nullopt);
  ASSERT_EQ(tracker.Update(3.8, std::nullopt).state, TrackState::kLost);
  for (int i = 0; i < 10; ++i) {
    const TrackedSteering s = tracker.Update(3.9 + 0.1 * i, Measured(-0.15, 14), 0.60);
    ASSERT_EQ(s.state, TrackState::kLost) << i;
    EXPECT_THAT(s.reason, ::testing::HasSubstr("a row missed"));
  }
  // ... and one of another width (another field, a camera moved) once
  // reacquire_frames agree on it.
  const TrackedSteering first = tracker.Update(5.0, Measured(0.02, 1), 0.20);
  EXPECT_EQ(first.state, TrackState::kLost);
  EXPECT_THAT(first.reason, ::testing::HasSubstr("not yet confirmed"));
  EXPECT_EQ(tracker.Update(5.1, Measured(0.02, 1), 0.20).state, TrackState::kLost);
  EXPECT_EQ(tracker.Update(5.2, Measured(0.02, 1), 0.20).state, TrackState::kTracking);
  // A tolerance of 0 turns the check off.
  LaneTrackerOptions off;
  off.width_tolerance = 0;
  LaneTracker unchecked(off);
  unchecked.Update(0.0, Measured(0.0, 0), 0.30);
  EXPECT_EQ(unchecked.Update(0.1, Measured(0.0, 0), 0.90).state, TrackState::kTracking);
}

// The demo's cab view: the first lane found was a wrong, narrow one; the
// field's lanes after it, three times as wide, were refused as "another
// lane" and then, the track lost, as "a row missed" for good. One frame's
// width is not the field's: the lanes that follow go into it, and only then
// does it hold other widths back.
TEST(LaneTracker, AWidthSeenInOneFrameIsNotYetTheFields) {
  LaneTracker tracker;
  ASSERT_EQ(tracker.Update(0.0, Measured(0.0, 0), 0.05).state, TrackState::kTracking);
  for (int i = 1; i < 10; ++i) {
    const TrackedSteering s = tracker.Update(0.1 * i, Measured(0.0, 0), 0.13);
    ASSERT_EQ(s.state, TrackState::kTracking) << i << ": " << s.reason;
  }
  // Now the width is known (about 0.13): twice as wide is a row missed.
  for (int i = 0; i < 7; ++i) tracker.Update(1.0 + 0.1 * i, std::nullopt);
  const TrackedSteering wide = tracker.Update(1.7, Measured(0.0, 0), 0.26);
  EXPECT_EQ(wide.state, TrackState::kLost);
  EXPECT_THAT(wide.reason, ::testing::HasSubstr("a row missed"));
  EXPECT_EQ(tracker.Update(1.8, Measured(0.0, 0), 0.125).state, TrackState::kTracking);
}

// What the navigator asks before it cuts a wide lane: the track's width
// once reacquire_frames lanes agree on it, and the innovation Update gates.
TEST(LaneTracker, TellsItsWidthAndTheInnovationOfAMeasurementWithoutChangingIt) {
  LaneTracker tracker;
  EXPECT_FALSE(tracker.InnovationSquared(0, Measured(0, 0)));  // no track yet
  for (int i = 0; i < 2; ++i) tracker.Update(i * 0.1, Measured(0.05, 1), 0.2);
  EXPECT_FALSE(tracker.KnownWidth());  // two lanes of three
  for (int i = 2; i < 20; ++i) tracker.Update(i * 0.1, Measured(0.05, 1), 0.2);
  ASSERT_TRUE(tracker.KnownWidth());
  EXPECT_NEAR(*tracker.KnownWidth(), 0.2, 1e-12);
  const double near = *tracker.InnovationSquared(2.0, Measured(0.06, 1));
  const double far = *tracker.InnovationSquared(2.0, Measured(0.25, 1));
  EXPECT_LT(near, 1.0);
  EXPECT_GT(far, tracker.options().gate);
  EXPECT_DOUBLE_EQ(*tracker.InnovationSquared(2.0, Measured(0.06, 1)), near);  // asking changed nothing
  // Update's gate is the same number: the far one is an outlier, the near one taken.
  EXPECT_EQ(tracker.Update(2.0, Measured(0.25, 1), 0.2).state, TrackState::kCoasting);
  EXPECT_EQ(tracker.Update(2.1, Measured(0.06, 1), 0.2).state, TrackState::kTracking);
  tracker.Reset();
  EXPECT_FALSE(tracker.KnownWidth());
}

// A lane between row centres is wider than one between the rows' edges:
// each kind's width is learned and checked apart, so that a detector that
// gives one kind in one frame and the other in the next keeps the track.
TEST(LaneTracker, EachKindOfLaneHasAWidthOfItsOwn) {
  LaneTracker tracker;
  for (int i = 0; i < 20; ++i) {
    const bool rows = i % 2 == 0;
    const TrackedSteering s = tracker.Update(i * 0.1, Measured(0.05, 1), rows ? 0.29 : 0.22, rows ? "row" : "boundary");
    EXPECT_EQ(s.state, TrackState::kTracking) << i << " " << s.reason;
  }
  EXPECT_NEAR(*tracker.KnownWidth("row"), 0.29, 1e-9);
  EXPECT_NEAR(*tracker.KnownWidth("boundary"), 0.22, 1e-9);
  EXPECT_FALSE(tracker.KnownWidth());  // no lane of the unnamed kind
  // Within a kind the width still tells another lane.
  const TrackedSteering wide = tracker.Update(2.0, Measured(0.05, 1), 0.29, "boundary");
  EXPECT_EQ(wide.state, TrackState::kCoasting);
  EXPECT_THAT(wide.reason, ::testing::HasSubstr("another lane"));
}

TEST(LaneTracker, SearchesUntilTheFirstLaneAndResetForgets) {
  LaneTracker tracker;
  EXPECT_EQ(tracker.Update(0.0, std::nullopt).state, TrackState::kSearching);
  EXPECT_EQ(tracker.Update(0.1, Measured(0.2, 0)).state, TrackState::kTracking);
  tracker.Reset();
  EXPECT_EQ(tracker.Update(0.0, std::nullopt).state, TrackState::kSearching);  // time starts again too
}

TEST(LaneTracker, TimeMustMoveForwardAndOptionsAreChecked) {
  LaneTracker tracker;
  tracker.Update(1.0, Measured(0, 0));
  EXPECT_THROW(tracker.Update(1.0, Measured(0, 0)), InputError);
  EXPECT_THROW(tracker.Update(0.5, Measured(0, 0)), InputError);
  LaneTrackerOptions bad;
  bad.reacquire_frames = 0;
  try {
    LaneTracker{bad};
    ADD_FAILURE() << "reacquire_frames 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("reacquire_frames"));
  }
  bad = {};
  bad.coast_s = -1;
  EXPECT_THROW(LaneTracker{bad}, ConfigError);
  bad = {};
  bad.width_tolerance = 1;
  EXPECT_THROW(LaneTracker{bad}, ConfigError);
  bad = {};
  bad.kind_width_tolerance["structure"] = -0.1;
  try {
    LaneTracker{bad};
    ADD_FAILURE() << "a negative tolerance accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("kind_width_tolerance.structure"));
  }
  bad = {};
  bad.lane_margin = 1.5;
  EXPECT_THROW(LaneTracker{bad}, ConfigError);
}

// Lanes between rows of the ground's structure vary more in width than the
// network's: a kind's own tolerance (45% for "structure" by default) takes
// a lane 40% wider that the default kind (30%) refuses; a lane of twice the
// width (a row missed) is another lane in both.
TEST(LaneTracker, AKindOfLaneMayHaveAToleranceOfItsOwn) {
  const LaneTrackerOptions defaults;
  EXPECT_DOUBLE_EQ(defaults.WidthToleranceOf("structure"), 0.45);
  EXPECT_DOUBLE_EQ(defaults.WidthToleranceOf("row"), defaults.width_tolerance);
  for (const std::string kind : {"row", "structure"}) {
    LaneTracker tracker;
    for (int i = 0; i < 10; ++i) tracker.Update(i * 0.1, Measured(0.0, 1), 0.10, kind);
    const TrackedSteering wider = tracker.Update(1.0, Measured(0.0, 1), 0.14, kind);
    EXPECT_EQ(wider.state, kind == "structure" ? TrackState::kTracking : TrackState::kCoasting) << kind;
    const TrackedSteering doubled = tracker.Update(1.1, Measured(0.0, 1), 0.20, kind);
    EXPECT_EQ(doubled.state, TrackState::kCoasting) << kind;
    EXPECT_THAT(doubled.reason, ::testing::HasSubstr(kind == "structure" ? "tolerance 45%" : "tolerance 30%"));
  }
}

}  // namespace
}  // namespace agronav

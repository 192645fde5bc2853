#include "runtime/pipeline/steadiness_meter.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

NavState State(DriveState drive, std::optional<double> tracked_heading, std::optional<double> frame_heading,
               double tracked_offset = 0) {
  NavState s;
  s.state = drive;
  if (tracked_heading) s.tracked.steering = Steering{0, tracked_offset, *tracked_heading};
  if (frame_heading) s.frame.lane.steering = Steering{0, 0, *frame_heading};
  return s;
}

// By hand: five frames follow, follow, coast, stop, follow (3 changes); the
// tracked heading 1, 3, 2.5, none, 10: changes 2 and 0.5 (none across the
// gap); nearest rank of two sorted values (0.5, 2): p50 the first, p95 the
// second.
TEST(SteadinessMeter, CountsStatesAndChangesByHand) {
  SteadinessMeter meter(100);
  meter.Add(State(DriveState::kFollow, 1.0, 1.0, 0.10));
  meter.Add(State(DriveState::kFollow, 3.0, 4.0, 0.12));
  meter.Add(State(DriveState::kCoast, 2.5, std::nullopt, 0.11));
  meter.Add(State(DriveState::kStop, std::nullopt, std::nullopt));
  meter.Add(State(DriveState::kFollow, 10.0, 9.0, 0.3));
  const DriveSteadiness d = meter.Result();
  EXPECT_EQ(d.frames, 5);
  EXPECT_EQ(d.follow, 3);
  EXPECT_EQ(d.coast, 1);
  EXPECT_EQ(d.stop, 1);
  EXPECT_EQ(d.state_changes, 3);
  EXPECT_DOUBLE_EQ(d.StateChangesPer100Frames(), 60);
  EXPECT_EQ(d.tracked_heading_change_deg.count, 2);
  EXPECT_DOUBLE_EQ(d.tracked_heading_change_deg.p50, 0.5);
  EXPECT_DOUBLE_EQ(d.tracked_heading_change_deg.p95, 2.0);
  EXPECT_DOUBLE_EQ(d.tracked_heading_change_deg.max, 2.0);
  EXPECT_EQ(d.tracked_offset_change.count, 2);
  EXPECT_NEAR(d.tracked_offset_change.max, 0.02, 1e-12);
  // Each frame's own heading: 1 -> 4 only (the frames after have none before them).
  EXPECT_EQ(d.frame_heading_change_deg.count, 1);
  EXPECT_DOUBLE_EQ(d.frame_heading_change_deg.p95, 3.0);
}

// Twenty changes 1..20: nearest rank p50 = the 10th (10), p95 = the 19th (19).
TEST(SteadinessMeter, NearestRankPercentiles) {
  SteadinessMeter meter(100);
  double heading = 0;
  meter.Add(State(DriveState::kFollow, heading, heading));
  for (int step = 20; step >= 1; --step) {  // any order: the percentiles sort
    heading += (step % 2 ? 1 : -1) * step;
    meter.Add(State(DriveState::kFollow, heading, heading));
  }
  const ChangeStats c = meter.Result().tracked_heading_change_deg;
  EXPECT_EQ(c.count, 20);
  EXPECT_DOUBLE_EQ(c.p50, 10);
  EXPECT_DOUBLE_EQ(c.p95, 19);
  EXPECT_DOUBLE_EQ(c.max, 20);
  EXPECT_EQ(meter.Result().state_changes, 0);
}

// A ring of 3 frames: only the last three frames' states and changes count.
TEST(SteadinessMeter, KeepsTheLastFramesOnly) {
  SteadinessMeter meter(3);
  meter.Add(State(DriveState::kStop, 0.0, 0.0));
  meter.Add(State(DriveState::kFollow, 50.0, 50.0));  // a change of 50, and of state
  for (int i = 0; i < 3; ++i) meter.Add(State(DriveState::kFollow, 50.0 + i, 50.0 + i));
  const DriveSteadiness d = meter.Result();
  EXPECT_EQ(d.frames, 3);
  EXPECT_EQ(d.follow, 3);
  EXPECT_EQ(d.state_changes, 0);
  EXPECT_DOUBLE_EQ(d.tracked_heading_change_deg.max, 1.0);
}

}  // namespace
}  // namespace agronav

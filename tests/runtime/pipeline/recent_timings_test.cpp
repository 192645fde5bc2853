#include "runtime/pipeline/recent_timings.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

StageTiming Timed(double ms) { return {ms, ms / 10, ms + 1}; }

// By hand: the medians of what the ring holds, the oldest frames dropped.
TEST(RecentTimings, MediansOfTheLastFramesOnly) {
  RecentTimings timings(3);
  EXPECT_EQ(timings.Medians().total_ms, 0);  // none yet
  timings.Add(Timed(10));
  timings.Add(Timed(30));
  EXPECT_DOUBLE_EQ(timings.Medians().segmentation_ms, 20);  // an even count: the mean of the middle two
  timings.Add(Timed(20));
  EXPECT_DOUBLE_EQ(timings.Medians().segmentation_ms, 20);
  for (const double ms : {100.0, 200.0}) timings.Add(Timed(ms));  // 10 and 30 drop out: 20, 100, 200
  const StageTiming m = timings.Medians();
  EXPECT_DOUBLE_EQ(m.segmentation_ms, 100);
  EXPECT_DOUBLE_EQ(m.lines_ms, 10);
  EXPECT_DOUBLE_EQ(m.total_ms, 101);
  for (int i = 0; i < 3; ++i) timings.Add(Timed(5));  // the ring wraps: only the 5s are left
  EXPECT_DOUBLE_EQ(timings.Medians().segmentation_ms, 5);
}

}  // namespace
}  // namespace agronav

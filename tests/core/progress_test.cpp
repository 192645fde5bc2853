#include "agronav/progress.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

TEST(ProgressBar, ShowsCountRateAndEta) {
  const std::string line = ProgressBar::Render("frames", 10, 40, 5.0, "3 lanes", 10);
  // 10 of 40 in 5 s: 2 it/s, 30 left -> 15 s.
  EXPECT_EQ(line, "frames  10/40 [==>       ]   2.0 it/s  ETA 00:15  3 lanes");
}

TEST(ProgressBar, UnknownTotalShowsElapsedTime) {
  EXPECT_EQ(ProgressBar::Render("camera", 30, -1, 75.0, "", 10), "camera  30   0.4 it/s  elapsed 01:15");
}

TEST(ProgressBar, LongEtaUsesHours) {
  const std::string line = ProgressBar::Render("train", 1, 10001, 1.0, "", 4);
  EXPECT_NE(line.find("ETA 2:46:40"), std::string::npos) << line;
}

TEST(ProgressBar, ResumedItemsCountInTheBarNotInTheRate) {
  // Resumed at 1100 of 1800, 20 more in 10 s: 2 it/s, 680 left -> 5:40.
  const std::string line = ProgressBar::Render("train", 1120, 1800, 10.0, "", 10, 1100);
  EXPECT_EQ(line, "train  1120/1800 [======>   ]   2.0 it/s  ETA 05:40");
}

}  // namespace
}  // namespace agronav

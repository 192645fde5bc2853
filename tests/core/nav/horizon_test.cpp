#include "agronav/horizon.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

const ImageSize kSize{320, 240};

// Sky above y = y0 + slope * x, soil below; the true line by hand.
cv::Mat SkyOverSoil(double y0, double slope) {
  cv::Mat labels(kSize.height, kSize.width, CV_8UC1, cv::Scalar(adaptation::kSoil));
  for (int x = 0; x < kSize.width; ++x)
    for (int y = 0; y < kSize.height && y < y0 + slope * x; ++y) labels.at<std::uint8_t>(y, x) = adaptation::kSky;
  return labels;
}

ScoredLine Segment(double x1, double y1, double x2, double y2) { return {Line{{x1, y1}, {x2, y2}}, 1.0, {}}; }

TEST(EstimateHorizon, FindsATiltedSkyEdgeWithinAPixel) {
  const auto horizon = EstimateHorizon(SkyOverSoil(60, 0.1), {});
  ASSERT_TRUE(horizon);
  // The ground's first row in column x is ceil(60 + 0.1 x).
  EXPECT_NEAR(horizon->p1.y, 60.5, 1.0);
  EXPECT_NEAR(horizon->p2.y, 60 + 0.1 * 319 + 0.5, 1.0);
  EXPECT_DOUBLE_EQ(horizon->p1.x, 0);
  EXPECT_DOUBLE_EQ(horizon->p2.x, 319);
}

TEST(EstimateHorizon, ATreeLineAndAPersonAgainstTheSkyDoNotMoveIt) {
  cv::Mat labels = SkyOverSoil(80, 0);
  labels(cv::Rect(0, 70, 320, 10)).setTo(adaptation::kOther);       // trees on the horizon: above it
  labels(cv::Rect(40, 40, 12, 120)).setTo(adaptation::kHuman);       // a person: the column says nothing
  labels(cv::Rect(200, 30, 20, 50)).setTo(adaptation::kVegetation);  // a crown labelled as plants: an outlier
  const auto horizon = EstimateHorizon(labels, {});
  ASSERT_TRUE(horizon);
  EXPECT_NEAR(horizon->p1.y, 80, 0.5);
  EXPECT_NEAR(horizon->p2.y, 80, 0.5);
}

TEST(EstimateHorizon, NothingWithoutEnoughSkyOrWhenOff) {
  cv::Mat soil(kSize.height, kSize.width, CV_8UC1, cv::Scalar(adaptation::kSoil));
  EXPECT_FALSE(EstimateHorizon(soil, {}));
  cv::Mat corner = soil.clone();
  corner(cv::Rect(0, 0, 40, 30)).setTo(adaptation::kSky);  // 1 column in 8: under the 25% needed
  EXPECT_FALSE(EstimateHorizon(corner, {}));
  HorizonOptions off;
  off.enabled = false;
  EXPECT_FALSE(EstimateHorizon(SkyOverSoil(60, 0), off));
  cv::Mat all_sky(kSize.height, kSize.width, CV_8UC1, cv::Scalar(adaptation::kSky));
  EXPECT_FALSE(EstimateHorizon(all_sky, {}));  // no ground under it
}

TEST(HorizonRowAt, TheLineThroughTheHorizonAtAnyColumn) {
  // Through (10, 50) and (110, 70): slope 0.2, by hand.
  const Line horizon{{10, 50}, {110, 70}};
  EXPECT_DOUBLE_EQ(HorizonRowAt(horizon, 10), 50);
  EXPECT_DOUBLE_EQ(HorizonRowAt(horizon, 60), 60);
  EXPECT_DOUBLE_EQ(HorizonRowAt(horizon, -40), 40);  // beyond the segment: the infinite line
  EXPECT_DOUBLE_EQ(HorizonRowAt(horizon, 310), 110);
  // A vertical one (never estimated): its higher end.
  EXPECT_DOUBLE_EQ(HorizonRowAt(Line{{5, 80}, {5, 30}}, 200), 30);
}

TEST(KeepLinesBelowHorizon, DropsTheSkyEdgeAndLinesAboveItKeepsRowsHeadingForIt) {
  const Line horizon{{0, 60}, {319, 60}};
  const std::vector<ScoredLine> lines = {
      Segment(150, 60, 40, 239),   // a row from the bottom to the horizon: kept
      Segment(170, 60, 300, 239),  // its neighbour: kept
      Segment(0, 58, 319, 64),     // the sky / field edge itself: dropped (along it)
      Segment(0, 20, 319, 50),     // in the sky: dropped
      Segment(0, 150, 319, 160),   // crosses the field at 1.8 deg: dropped (a furrow across, a headland)
      Segment(0, 90, 120, 30),     // reaches 30 px below the horizon of 179: dropped
      Segment(0, 140, 140, 60),    // a far side row, 80 px below (45%): kept
  };
  const auto kept = KeepLinesBelowHorizon(lines, horizon, kSize, {});
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_DOUBLE_EQ(kept[0].line.p2.x, 40);
  EXPECT_DOUBLE_EQ(kept[1].line.p2.x, 300);
  EXPECT_DOUBLE_EQ(kept[2].line.p1.y, 140);
  // Without a horizon (a camera looking down) every line stays.
  EXPECT_EQ(KeepLinesBelowHorizon(lines, std::nullopt, kSize, {}).size(), lines.size());
}

TEST(KeepLinesBelowHorizon, ATiltedHorizonIsFollowedAlongTheImage) {
  const Line horizon{{0, 40}, {319, 120}};  // rolled: 14 deg
  // Parallel to the horizon, well below it: the angle rule drops it.
  EXPECT_TRUE(KeepLinesBelowHorizon({Segment(0, 140, 319, 220)}, horizon, kSize, {}).empty());
  // Level but crossing the tilted horizon at 14 deg, its low end 100 px
  // below the horizon's 40 at x = 0: kept.
  EXPECT_EQ(KeepLinesBelowHorizon({Segment(0, 140, 319, 140)}, horizon, kSize, {}).size(), 1u);
}

TEST(HorizonOptions, ValidateNamesTheField) {
  HorizonOptions o;
  o.min_depth_fraction = 1;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("horizon.min_depth_fraction = 1"));
  }
  o = {};
  o.min_angle_deg = 50;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.min_sky_columns = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
  EXPECT_NO_THROW(HorizonOptions{}.Validate());
}

}  // namespace
}  // namespace agronav

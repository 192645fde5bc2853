#include "agronav/lane.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

const ImageSize kSize{640, 480};

// A line through (x_bottom, 479) and (x_top, 0).
ScoredLine Through(double x_top, double x_bottom) { return {Line{{x_top, 0}, {x_bottom, 479}}, 1.0, {}}; }

TEST(EstimateLane, PicksThePairBracketingTheBottomCentre) {
  // Not "the first two": the nearest line on each side of x = 320 at the bottom.
  const std::vector<ScoredLine> lines = {Through(300, 20), Through(310, 200), Through(330, 450), Through(340, 620)};
  const LaneEstimate lane = EstimateLane(lines, kSize, {});
  ASSERT_EQ(lane.status, LaneStatus::kOk) << lane.reason;
  EXPECT_TRUE(lane.reason.empty());
  EXPECT_DOUBLE_EQ(lane.lane->left.p2.x, 200);
  EXPECT_DOUBLE_EQ(lane.lane->right.p2.x, 450);
  EXPECT_DOUBLE_EQ(LaneWidth(*lane.lane, kSize), 250.0 / 640);
  // A horizontal boundary has no width at the bottom row.
  EXPECT_EQ(LaneWidth({Line{{0, 100}, {639, 100}}, lane.lane->right}, kSize), 0.0);
}

TEST(EstimateLane, WeakLinesBetweenRowsDoNotBoundTheLane) {
  // Rows at 150 and 500 (scores 0.9, 0.8) and a weak response at 360 between them.
  std::vector<ScoredLine> lines = {Through(250, 150), Through(350, 500), Through(330, 360)};
  lines[0].score = 0.9;
  lines[1].score = 0.8;
  lines[2].score = 0.3;
  EXPECT_DOUBLE_EQ(EstimateLane(lines, kSize, {}).lane->right.p2.x, 360);  // every line counts
  LaneOptions options;
  options.min_relative_score = 0.5;  // 0.3 < 0.5 * 0.9
  const LaneEstimate lane = EstimateLane(lines, kSize, options);
  ASSERT_EQ(lane.status, LaneStatus::kOk) << lane.reason;
  EXPECT_DOUBLE_EQ(lane.lane->left.p2.x, 150);
  EXPECT_DOUBLE_EQ(lane.lane->right.p2.x, 500);
  options.min_relative_score = 0.95;  // only the best line is left: no lane, and the reason says so
  EXPECT_THAT(EstimateLane(lines, kSize, options).reason, HasSubstr("no usable line right"));
}

TEST(EstimateLane, CentrelineIsTheRowMidpointOverTheBottomThird) {
  LaneOptions options;
  options.centerline_step_px = 10;
  const LaneEstimate lane = EstimateLane({Through(300, 200), Through(340, 480)}, kSize, options);
  ASSERT_EQ(lane.status, LaneStatus::kOk);
  ASSERT_FALSE(lane.centerline.empty());
  EXPECT_DOUBLE_EQ(lane.centerline.front().y, 320);  // ceil(2 * 480 / 3)
  EXPECT_DOUBLE_EQ(lane.centerline.back().y, 479);
  for (const Point& p : lane.centerline) {
    // Hand computation: left x(y) = 300 - 100 y / 479, right x(y) = 340 + 140 y / 479.
    const double expected = 0.5 * ((300 - 100 * p.y / 479) + (340 + 140 * p.y / 479));
    EXPECT_NEAR(p.x, expected, 1e-9) << p.y;
  }
  EXPECT_EQ(lane.centerline.size(), 17u);  // 320, 330, ..., 470, then 479
}

TEST(EstimateLane, SteeringSignConventions) {
  // Lane centre at the bottom: (200 + 480) / 2 = 340 -> 20 px right of centre.
  const LaneEstimate lane = EstimateLane({Through(300, 200), Through(340, 480)}, kSize, {});
  ASSERT_EQ(lane.status, LaneStatus::kOk);
  EXPECT_NEAR(lane.steering->offset_px, 20, 1e-9);
  EXPECT_NEAR(lane.steering->offset, 20.0 / 640, 1e-12);
  // The centre moves from 340 (row 479) to 320 at the top: it leans left going up.
  const double slope = (320.0 - 340.0) / 479.0;  // dx per row going up
  EXPECT_NEAR(lane.steering->heading_deg, std::atan(slope) * 180 / M_PI, 1e-9);
  EXPECT_LT(lane.steering->heading_deg, 0);

  // Mirrored lane: mirrored signs.
  const LaneEstimate mirrored = EstimateLane({Through(340, 440), Through(300, 160)}, kSize, {});
  ASSERT_EQ(mirrored.status, LaneStatus::kOk);
  EXPECT_NEAR(mirrored.steering->offset_px, -20, 1e-9);
  EXPECT_NEAR(mirrored.steering->heading_deg, -lane.steering->heading_deg, 1e-9);
}

TEST(EstimateLane, ParallelBoundariesFromAnAerialCameraAreALane) {
  const LaneEstimate lane = EstimateLane({Through(200, 200), Through(440, 440)}, kSize, {});
  ASSERT_EQ(lane.status, LaneStatus::kOk) << lane.reason;
  EXPECT_NEAR(lane.steering->offset_px, 0, 1e-9);
  EXPECT_NEAR(lane.steering->heading_deg, 0, 1e-9);
}

// Three lanes of rows through one vanishing point (320, -100): the cuts
// pass through it too, and split every image row's span equally.
TEST(NeighbouringLanes, EveryTwoNeighbouringLinesThatMakeALane) {
  // At the bottom, by hand: 20, 200, 450, 460 (a lane 10 px wide: narrower
  // than 3% of 640), 620, the same line twice, one too tilted, one that
  // crosses its neighbour in the lane region, given out of order.
  const std::vector<ScoredLine> lines = {Through(330, 450), Through(300, 20),  Through(340, 620),
                                         Through(330, 450), Through(310, 200), Through(320, 460),
                                         {Line{{0, 470}, {639, 479}}, 1.0, {}}, Through(200, 660)};
  const std::vector<LaneBoundaries> lanes = NeighbouringLanes(lines, kSize, {});
  // 20|200, 200|450, 460|620; 450|460 too narrow; 620|660 meet at row 372.6
  // (40 px apart at the bottom, closing 180 px over the image height), inside the
  // lane region (rows 320 on).
  ASSERT_EQ(lanes.size(), 3u);
  EXPECT_DOUBLE_EQ(*XAtRow(lanes[0].left, 479), 20);
  EXPECT_DOUBLE_EQ(*XAtRow(lanes[0].right, 479), 200);
  EXPECT_DOUBLE_EQ(*XAtRow(lanes[1].right, 479), 450);
  EXPECT_DOUBLE_EQ(*XAtRow(lanes[2].left, 479), 460);
  EXPECT_DOUBLE_EQ(*XAtRow(lanes[2].right, 479), 620);
  // EstimateLane's lane is the one of them around the bottom centre.
  const LaneEstimate own = EstimateLane(lines, kSize, {});
  ASSERT_EQ(own.status, LaneStatus::kOk);
  EXPECT_DOUBLE_EQ(*XAtRow(own.lane->left, 479), 200);
  EXPECT_DOUBLE_EQ(*XAtRow(own.lane->right, 479), 450);
  EXPECT_TRUE(NeighbouringLanes({Through(300, 20)}, kSize, {}).empty());
}

TEST(SplitLane, CutsALaneOfSeveralRowsIntoEqualSharesOfEachRow) {
  const auto through_vp = [](double x_bottom) { return Line{{320, -100}, {x_bottom, 479}}; };
  const LaneBoundaries wide{through_vp(80), through_vp(530)};
  const std::vector<LaneBoundaries> cuts = SplitLane(wide, kSize, 3);
  ASSERT_EQ(cuts.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(*XAtRow(cuts[i].left, 479), 80 + 150 * i, 1e-9) << i;
    EXPECT_NEAR(*XAtRow(cuts[i].right, 479), 230 + 150 * i, 1e-9) << i;
    EXPECT_NEAR(*XAtRow(cuts[i].left, -100), 320, 1e-9) << i;  // the vanishing point
    EXPECT_NEAR(LaneWidth(cuts[i], kSize), LaneWidth(wide, kSize) / 3, 1e-12) << i;
    if (i > 0) {
      EXPECT_DOUBLE_EQ(*XAtRow(cuts[i].left, 200), *XAtRow(cuts[i - 1].right, 200)) << i;
    }
  }
  // The middle cut of a lane centred on the image is centred too.
  const LaneBoundaries centred{through_vp(95), through_vp(545)};
  EXPECT_NEAR(SteeringFrom(SplitLane(centred, kSize, 3)[1], kSize, {}).offset_px, 0, 1e-9);
  EXPECT_EQ(SplitLane(wide, kSize, 1).size(), 1u);
  EXPECT_TRUE(SplitLane({Line{{0, 100}, {639, 100}}, wide.right}, kSize, 2).empty());  // a horizontal boundary
}

TEST(EstimateLane, NoLaneCasesGiveReasonsNotCrashes) {
  EXPECT_THAT(EstimateLane({}, kSize, {}).reason, HasSubstr("no lines"));

  const LaneEstimate one_side = EstimateLane({Through(100, 100), Through(200, 250)}, kSize, {});
  EXPECT_EQ(one_side.status, LaneStatus::kNoLane);
  EXPECT_THAT(one_side.reason, HasSubstr("right of the bottom centre"));
  EXPECT_FALSE(one_side.lane.has_value());
  EXPECT_TRUE(one_side.centerline.empty());
  EXPECT_FALSE(one_side.steering.has_value());

  // Boundaries crossing at row ~400, inside the bottom third.
  const LaneEstimate crossing = EstimateLane({Through(620, 300), Through(20, 340)}, kSize, {});
  EXPECT_EQ(crossing.status, LaneStatus::kNoLane);
  EXPECT_THAT(crossing.reason, HasSubstr("cross"));

  const LaneEstimate narrow = EstimateLane({Through(318, 318), Through(322, 322)}, kSize, {});
  EXPECT_EQ(narrow.status, LaneStatus::kNoLane);
  EXPECT_THAT(narrow.reason, HasSubstr("too narrow"));

  // A horizon line and a line outside the image are not boundaries.
  const std::vector<ScoredLine> unusable = {{Line{{0, 100}, {639, 110}}, 1, {}}, Through(-400, -300), Through(350, 500)};
  const LaneEstimate none = EstimateLane(unusable, kSize, {});
  EXPECT_EQ(none.status, LaneStatus::kNoLane);
  EXPECT_THAT(none.reason, HasSubstr("1 usable"));

  const LaneEstimate degenerate = EstimateLane({{Line{{5, 5}, {5, 5}}, 1, {}}}, kSize, {});
  EXPECT_EQ(degenerate.status, LaneStatus::kNoLane);
}

TEST(SteeringFromCenterline, AgreesWithTheLaneItCameFrom) {
  const LaneEstimate lane = EstimateLane({Through(300, 200), Through(340, 480)}, kSize, {});
  ASSERT_EQ(lane.status, LaneStatus::kOk);
  const auto s = SteeringFromCenterline(lane.centerline, kSize);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->offset_px, lane.steering->offset_px, 1e-9);
  EXPECT_NEAR(s->heading_deg, lane.steering->heading_deg, 1e-9);
  EXPECT_FALSE(SteeringFromCenterline({{1, 5}}, kSize).has_value());
  EXPECT_FALSE(SteeringFromCenterline({{1, 5}, {3, 5}}, kSize).has_value());  // one row: no direction
}

TEST(LaneOptions, ValidateNamesTheField) {
  LaneOptions options;
  options.top_fraction = 1.5;
  try {
    options.Validate();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lane.top_fraction"));
  }
  options = {};
  options.centerline_step_px = 0;
  EXPECT_THROW(options.Validate(), ConfigError);
  options = {};
  options.min_relative_score = 1.5;
  EXPECT_THROW(options.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav

#include "agronav/vanishing_point.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr ImageSize kSize{640, 360};

// The border-to-border line through `a` and `b`.
ScoredLine Through(Point a, Point b, double score) { return {*ClipToImage({a, b}, kSize), score, {}}; }

TEST(VanishingPoint, DropsTheLineThatCrossesTheRowsAndFindsThePoint) {
  const Point vp{300, 30};
  std::vector<ScoredLine> lines;
  for (double x : {40.0, 180.0, 330.0, 470.0, 600.0}) lines.push_back(Through(vp, {x, 359}, 0.5));
  lines.push_back(Through({0, 200}, {639, 340}, 0.9));  // a strong stray line across the rows
  const VanishingPointFit fit = FitVanishingPoint(lines, kSize, {});
  ASSERT_EQ(fit.lines.size(), 5u);
  for (const ScoredLine& l : fit.lines) EXPECT_DOUBLE_EQ(l.score, 0.5);
  ASSERT_TRUE(fit.point.has_value());
  EXPECT_NEAR(fit.point->x, vp.x, 1e-6);
  EXPECT_NEAR(fit.point->y, vp.y, 1e-6);
  EXPECT_FALSE(fit.parallel);
  EXPECT_NEAR(fit.support, 2.5, 1e-9);
}

TEST(VanishingPoint, ParallelRowsOfAnAerialViewMeetAtInfinity) {
  std::vector<ScoredLine> lines;
  const double dx = std::tan(10 * M_PI / 180) * 359;  // all tilted 10 degrees
  for (double x : {60.0, 200.0, 340.0, 480.0}) lines.push_back(Through({x, 0}, {x + dx, 359}, 0.4));
  lines.push_back(Through({100, 0}, {500, 359}, 0.6));  // crosses them
  const VanishingPointFit fit = FitVanishingPoint(lines, kSize, {});
  EXPECT_TRUE(fit.parallel);
  EXPECT_FALSE(fit.point.has_value());
  ASSERT_EQ(fit.lines.size(), 4u);
  for (const ScoredLine& l : fit.lines) EXPECT_DOUBLE_EQ(l.score, 0.4);
}

// Lines that meet only in the near field do not make a vanishing point:
// the fit keeps everything rather than trusting such a point.
TEST(VanishingPoint, APointInTheNearFieldIsNotAVanishingPoint) {
  const Point near{320, 300};
  std::vector<ScoredLine> lines = {Through(near, {100, 0}, 0.5), Through(near, {500, 0}, 0.5),
                                   Through(near, {320, 0}, 0.5)};
  const VanishingPointFit fit = FitVanishingPoint(lines, kSize, {});
  EXPECT_EQ(fit.lines.size(), 3u);
  EXPECT_FALSE(fit.point.has_value());
  EXPECT_FALSE(fit.parallel);
}

TEST(VanishingPoint, FewLinesOrDisabledAreKeptAsTheyAre) {
  std::vector<ScoredLine> two = {Through({300, 30}, {40, 359}, 0.5), Through({0, 200}, {639, 340}, 0.9)};
  EXPECT_EQ(FitVanishingPoint(two, kSize, {}).lines.size(), 2u);
  std::vector<ScoredLine> lines;
  for (double x : {40.0, 330.0, 600.0}) lines.push_back(Through({300, 30}, {x, 359}, 0.5));
  lines.push_back(Through({0, 200}, {639, 340}, 0.9));
  VanishingPointOptions off;
  off.enabled = false;
  EXPECT_EQ(FitVanishingPoint(lines, kSize, off).lines.size(), 4u);
  EXPECT_EQ(FitVanishingPoint(lines, kSize, {}).lines.size(), 3u);
}

TEST(VanishingPoint, ToleranceDecidesWhatAgrees) {
  std::vector<ScoredLine> lines;
  for (double x : {40.0, 330.0, 600.0}) lines.push_back(Through({300, 30}, {x, 359}, 0.5));
  // Through a point 12 px beside the vanishing point: about 2.2 degrees off from its bottom end.
  lines.push_back(Through({312, 30}, {180, 359}, 0.3));
  VanishingPointOptions tight;
  tight.tolerance_deg = 1.0;
  EXPECT_EQ(FitVanishingPoint(lines, kSize, tight).lines.size(), 3u);
  VanishingPointOptions loose;
  loose.tolerance_deg = 4.0;
  EXPECT_EQ(FitVanishingPoint(lines, kSize, loose).lines.size(), 4u);
}

TEST(VanishingPoint, BadOptionsNameTheField) {
  VanishingPointOptions o;
  o.tolerance_deg = 50;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.max_row_fraction = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.min_lines = 1;
  EXPECT_THROW(o.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav

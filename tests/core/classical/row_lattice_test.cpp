#include "agronav/row_lattice.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr ImageSize kSize{640, 360};
constexpr double kBottom = 359;

ScoredLine Through(Point a, Point b, double score) { return {*ClipToImage({a, b}, kSize), score, {}}; }

double BottomCrossing(const LatticeRow& row) { return *XAtRow(row.line, kBottom); }

// Five rows 150 px apart at the bottom row (crossings 20, 170, 320, 470,
// 620), meeting at (320, 20); the teacher saw four of them, the middle one
// missed.
std::vector<ScoredLine> FieldWithAMissedRow() {
  const Point vp{320, 20};
  std::vector<ScoredLine> lines;
  for (double u : {20.0, 170.0, 470.0, 620.0}) lines.push_back(Through(vp, {u, kBottom}, 0.5));
  return lines;
}

TEST(RowLattice, FillsTheRowATeacherMissedBetweenTwoSeenRows) {
  const RowLattice lattice = FitRowLattice(FieldWithAMissedRow(), kSize, {});
  ASSERT_TRUE(lattice.found) << lattice.reason;
  ASSERT_TRUE(lattice.vanishing_point.has_value());
  EXPECT_NEAR(lattice.vanishing_point->x, 320, 1e-6);
  EXPECT_NEAR(lattice.vanishing_point->y, 20, 1e-6);
  EXPECT_NEAR(lattice.spacing, 150, 1e-6);
  ASSERT_EQ(lattice.rows.size(), 5u);
  const double expected[] = {20, 170, 320, 470, 620};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(BottomCrossing(lattice.rows[i]), expected[i], 1e-6) << i;
    EXPECT_EQ(lattice.rows[i].seen(), i != 2) << i;
  }
  EXPECT_EQ(lattice.seen(), 4);
  EXPECT_EQ(lattice.filled(), 1);
  EXPECT_NEAR(lattice.explained_share, 1.0, 1e-12);
  // Beyond the outermost seen rows, out to where a degree moves a crossing by
  // half the spacing (|lean| < 4.94 at lever 169.5 px): u = -130 .. -1330
  // and 770 .. 1970, neither confirmed nor ruled out.
  ASSERT_EQ(lattice.beyond.size(), 18u);
  EXPECT_NEAR(*XAtRow(lattice.beyond.front(), kBottom), -1330, 1e-6);
  EXPECT_NEAR(*XAtRow(lattice.beyond[8], kBottom), -130, 1e-6);
  EXPECT_NEAR(*XAtRow(lattice.beyond[9], kBottom), 770, 1e-6);
  EXPECT_NEAR(*XAtRow(lattice.beyond.back(), kBottom), 1970, 1e-6);
  for (const Line& l : lattice.beyond) EXPECT_NEAR(*XAtRow(l, 20), 320, 1e-6);
  // The filled row passes through the point too.
  const auto x_at_point = XAtRow(lattice.rows[2].line, 20);
  ASSERT_TRUE(x_at_point.has_value());
  EXPECT_NEAR(*x_at_point, 320, 1e-6);
}

// Half the spacing (and a third) explains the same candidates, with rows
// no candidate lies on: the lattice takes the true one.
TEST(RowLattice, TakesTheFundamentalSpacingNotAFraction) {
  const RowLattice lattice = FitRowLattice(FieldWithAMissedRow(), kSize, {});
  ASSERT_TRUE(lattice.found);
  EXPECT_NEAR(lattice.spacing, 150, 1e-6);
}

// A seen row's crossing is the candidates' weighted mean, not the lattice's
// prediction: the candidates are where the teacher saw the row.
TEST(RowLattice, KeepsASeenRowWhereItsCandidateIs) {
  std::vector<ScoredLine> lines = FieldWithAMissedRow();
  lines[1] = Through({320, 20}, {178, kBottom}, 0.5);  // 8 px off the lattice (tolerance 22.5 px)
  const RowLattice lattice = FitRowLattice(lines, kSize, {});
  ASSERT_TRUE(lattice.found);
  ASSERT_EQ(lattice.rows.size(), 5u);
  EXPECT_NEAR(BottomCrossing(lattice.rows[1]), 178, 1e-6);
  EXPECT_DOUBLE_EQ(lattice.rows[1].support, 0.5);
}

// A strong line off the lattice (on the point, between two rows) is not
// explained: the share tells a pseudo-labeller the teacher disagrees with
// the lattice.
TEST(RowLattice, ALineBetweenTheRowsLowersTheExplainedShare) {
  std::vector<ScoredLine> lines = FieldWithAMissedRow();
  // Half-way between 170 and 320: spacing 75 would explain it, at four
  // invented rows.
  lines.push_back(Through({320, 20}, {245, kBottom}, 0.5));
  const RowLattice lattice = FitRowLattice(lines, kSize, {});
  ASSERT_TRUE(lattice.found);
  EXPECT_NEAR(lattice.spacing, 150, 1e-6);
  EXPECT_EQ(lattice.rows.size(), 5u);
  EXPECT_NEAR(lattice.explained_share, 0.8, 1e-9);
  // ... and a line that misses the point is no row at all.
  lines.back() = Through({0, 200}, {639, 340}, 0.5);
  const RowLattice crossed = FitRowLattice(lines, kSize, {});
  ASSERT_TRUE(crossed.found);
  EXPECT_EQ(crossed.rows.size(), 5u);
  EXPECT_NEAR(crossed.explained_share, 0.8, 1e-9);
}

// A row leaning far from the vertical crosses the bottom row far outside the
// image, where a degree of its angle moves the crossing by more than half
// the spacing: the lattice cannot place it, and it counts neither way.
TEST(RowLattice, ARowNearTheHorizonCountsNeitherForNorAgainst) {
  std::vector<ScoredLine> lines = FieldWithAMissedRow();
  // Through the point, crossing the bottom row 60 px off the lattice's row at
  // -1480: a degree moves it by 169.5 px x (pi / 180) x (1 + 5.49^2) = 92 px.
  lines.push_back(Through({320, 20}, {-1540, kBottom}, 0.5));
  const RowLattice lattice = FitRowLattice(lines, kSize, {});
  ASSERT_TRUE(lattice.found);
  EXPECT_NEAR(lattice.spacing, 150, 1e-6);
  EXPECT_EQ(lattice.rows.size(), 5u);
  EXPECT_NEAR(lattice.explained_share, 1.0, 1e-12);
  // Measured in crossings alone it is a line off the lattice.
  RowLatticeOptions exact;
  exact.angle_precision_deg = 0;
  EXPECT_NEAR(FitRowLattice(lines, kSize, exact).explained_share, 2.0 / 2.5, 1e-9);
}

// From above the rows are parallel: the lattice places them along their
// common direction.
TEST(RowLattice, ParallelRowsOfAnAerialView) {
  const double dx = std::tan(8 * M_PI / 180) * kBottom;
  std::vector<ScoredLine> lines;
  for (double u : {60.0, 180.0, 420.0, 540.0}) lines.push_back(Through({u - dx, 0}, {u, kBottom}, 0.4));
  const RowLattice lattice = FitRowLattice(lines, kSize, {});
  ASSERT_TRUE(lattice.found) << lattice.reason;
  EXPECT_FALSE(lattice.vanishing_point.has_value());
  ASSERT_EQ(lattice.rows.size(), 5u);
  EXPECT_NEAR(BottomCrossing(lattice.rows[2]), 300, 1e-6);
  EXPECT_FALSE(lattice.rows[2].seen());
  const auto top = XAtRow(lattice.rows[2].line, 0);
  ASSERT_TRUE(top.has_value());
  EXPECT_NEAR(*top, 300 - dx, 1e-6);
  // Beyond: the row at -60 is out of view; the one at 660 enters it at the top.
  ASSERT_EQ(lattice.beyond.size(), 1u);
  EXPECT_NEAR(*XAtRow(lattice.beyond[0], kBottom), 660, 1e-6);
}

TEST(RowLattice, NoLatticeWithoutTwoRowsOnOnePoint) {
  EXPECT_FALSE(FitRowLattice({}, kSize, {}).found);
  const std::vector<ScoredLine> one = {Through({320, 20}, {170, kBottom}, 0.5)};
  const RowLattice single = FitRowLattice(one, kSize, {});
  EXPECT_FALSE(single.found);
  EXPECT_FALSE(single.reason.empty());
  // Three candidates on one row: no spacing places two rows.
  std::vector<ScoredLine> same;
  for (int i = 0; i < 3; ++i) same.push_back(Through({320, 20}, {170.0 + i, kBottom}, 0.5));
  EXPECT_FALSE(FitRowLattice(same, kSize, {}).found);
}

TEST(RowLattice, OptionsOutOfRangeAreRefused) {
  RowLatticeOptions o;
  o.tolerance = 0.5;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.min_spacing_fraction = 1.5;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.empty_row_cost = -1;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.angle_precision_deg = 10;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.vanishing_point.tolerance_deg = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
  EXPECT_NO_THROW(RowLatticeOptions{}.Validate());
}

}  // namespace
}  // namespace agronav

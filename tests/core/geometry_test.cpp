#include "agronav/geometry.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace agronav {
namespace {

const HoughGrid kGrid{{400, 400}, 100, 100};

// (y1, x1, y2, x2), the reference's order, as a Line.
Line Yx(double y1, double x1, double y2, double x2) { return Line{{x1, y1}, {x2, y2}}; }

void ExpectEndpoints(const std::optional<Line>& line, double y1, double x1, double y2, double x2) {
  ASSERT_TRUE(line.has_value());
  EXPECT_EQ(line->p1.y, y1);
  EXPECT_EQ(line->p1.x, x1);
  EXPECT_EQ(line->p2.y, y2);
  EXPECT_EQ(line->p2.x, x2);
}

TEST(HoughGrid, StepsMatchTheReferenceTable) {
  EXPECT_NEAR(kGrid.Irho(), 566.0 / 99, 1e-12);
  EXPECT_NEAR((HoughGrid{{100, 100}, 100, 100}.Irho()), 1.434343, 1e-6);
  EXPECT_NEAR((HoughGrid{{50, 50}, 100, 50}.Irho()), 1.448980, 1e-6);
  EXPECT_NEAR((HoughGrid{{25, 25}, 100, 25}.Irho()), 1.5, 1e-12);
  EXPECT_NEAR(kGrid.Dtheta(), M_PI / 100, 1e-15);
}

TEST(LineToBin, DocumentTestVectors) {
  auto bin = [](Line l) { const HoughBin b = LineToBin(l, kGrid); return std::make_pair(b.theta, b.rho); };
  EXPECT_EQ(bin(Yx(0, 300, 399, 300)), std::make_pair(0, 67));    // vertical x = 300
  EXPECT_EQ(bin(Yx(100, 0, 100, 399)), std::make_pair(50, 33));   // horizontal y = 100
  EXPECT_EQ(bin(Yx(0, 0, 399, 399)), std::make_pair(75, 50));     // diagonal
  EXPECT_EQ(bin(Yx(0, 399, 399, 0)), std::make_pair(25, 50));     // anti-diagonal
}

TEST(LineToBin, ThetaClampsInsteadOfWrapping) {
  // Direction just short of vertical rounds to theta = pi, i.e. bin 100: clamped to 99.
  const HoughBin b = LineToBin(Yx(0, 200, 399, 201), kGrid);
  EXPECT_EQ(b.theta, 99);
}

TEST(BinToLine, DocumentTestVectors) {
  ExpectEndpoints(BinToLine(0, 67, kGrid), 0, 297, 399, 297);
  ExpectEndpoints(BinToLine(50, 33, kGrid), 103, 0, 103, 399);
  ExpectEndpoints(BinToLine(75, 50, kGrid), 0, 0, 398, 399);
  ExpectEndpoints(BinToLine(25, 50, kGrid), 1, 399, 399, 1);
  ExpectEndpoints(BinToLine(40.5, 61.25, kGrid), 329, 0, 206, 399);
}

TEST(BinToLine, VerticalLineOffTheImageIsDropped) {
  // rho bin 99 at theta 0 is x = 200 + 49 * 5.72 = 480 > 399.
  EXPECT_FALSE(BinToLine(0, 99, kGrid).has_value());
}

TEST(BorderLine, ScanOrderPutsTopBeforeBottom) {
  // A steep line crossing top and bottom: P1 on the top border, P2 on the bottom.
  const auto line = BorderLine(200, 200, std::atan(10.0), {400, 400});
  ASSERT_TRUE(line.has_value());
  EXPECT_EQ(line->p1.y, 0);
  EXPECT_EQ(line->p2.y, 399);
}

TEST(BorderLine, MissingTheImageGivesNothing) {
  EXPECT_FALSE(BorderLine(0, 1000, 0.1, {400, 400}).has_value());
}

// Cases written by tests/reference/geometry_reference.py (numpy) from the
// reference formulas: every one must agree exactly.
TEST(Geometry, AgreesWithTheNumpyReferenceOnRandomCases) {
  std::ifstream in(test::TestData("geometry_cases.txt"));
  ASSERT_TRUE(in) << "missing tests/data/geometry_cases.txt";
  std::string text;
  int checked = 0;
  while (std::getline(in, text)) {
    if (text.empty() || text[0] == '#') continue;
    std::istringstream row(text);
    std::string kind;
    row >> kind;
    SCOPED_TRACE(text);
    if (kind == "bin2line") {
      double t, r;
      std::string first;
      row >> t >> r >> first;
      const auto line = BinToLine(t, r, kGrid);
      if (first == "none") {
        EXPECT_FALSE(line.has_value());
      } else {
        double x1, y2, x2;
        row >> x1 >> y2 >> x2;
        ExpectEndpoints(line, std::stod(first), x1, y2, x2);
      }
    } else if (kind == "line2bin") {
      double y1, x1, y2, x2;
      int t, r;
      row >> y1 >> x1 >> y2 >> x2 >> t >> r;
      const HoughBin bin = LineToBin(Yx(y1, x1, y2, x2), kGrid);
      EXPECT_EQ(bin.theta, t);
      EXPECT_EQ(bin.rho, r);
    } else if (kind == "rescale") {
      double y1, x1, y2, x2;
      int h, w;
      std::string first;
      row >> y1 >> x1 >> y2 >> x2 >> h >> w >> first;
      const auto line = RescaleLine(Yx(y1, x1, y2, x2), {400, 400}, {w, h});
      if (first == "none") {
        EXPECT_FALSE(line.has_value());
      } else {
        double a, b, c;
        row >> a >> b >> c;
        ExpectEndpoints(line, std::stod(first), a, b, c);
      }
    } else {
      FAIL() << "unknown case kind " << kind;
    }
    ++checked;
  }
  EXPECT_GT(checked, 700);
}

TEST(LineToBin, RoundTripsThroughBinToLineWithinHalfABin) {
  for (int t = 1; t < 100; t += 7) {
    for (int r = 20; r <= 80; r += 9) {
      const auto line = BinToLine(t, r, kGrid);
      ASSERT_TRUE(line.has_value());
      const HoughBin bin = LineToBin(*line, kGrid);
      EXPECT_NEAR(bin.theta, t, 1) << t << "," << r;
      EXPECT_NEAR(bin.rho, r, 1) << t << "," << r;
    }
  }
}

TEST(LineHelpers, XAtRowIntersectionAndClip) {
  const Line diagonal{{0, 0}, {10, 10}};
  EXPECT_DOUBLE_EQ(*XAtRow(diagonal, 4), 4);
  EXPECT_FALSE(XAtRow(Line{{0, 5}, {9, 5}}, 3).has_value());

  const auto cross = Intersection(diagonal, Line{{0, 10}, {10, 0}});
  ASSERT_TRUE(cross.has_value());
  EXPECT_DOUBLE_EQ(cross->x, 5);
  EXPECT_DOUBLE_EQ(cross->y, 5);
  EXPECT_FALSE(Intersection(diagonal, Line{{1, 0}, {11, 10}}).has_value());

  const auto clipped = ClipToImage(Line{{2, 2}, {3, 3}}, {100, 50});
  ASSERT_TRUE(clipped.has_value());
  EXPECT_NEAR(clipped->p1.x, 0, 1e-12);
  EXPECT_NEAR(clipped->p1.y, 0, 1e-12);
  EXPECT_NEAR(clipped->p2.x, 49, 1e-12);
  EXPECT_NEAR(clipped->p2.y, 49, 1e-12);
  EXPECT_FALSE(ClipToImage(Line{{-10, 0}, {-10, 5}}, {100, 50}).has_value());
}

TEST(ScaleLine, MapsPixelCentres) {
  const Line scaled = ScaleLine(Line{{0, 0}, {159.5, 89.5}}, {160, 90}, {640, 360});
  EXPECT_DOUBLE_EQ(scaled.p1.x, 1.5);
  EXPECT_DOUBLE_EQ(scaled.p1.y, 1.5);
  EXPECT_DOUBLE_EQ(scaled.p2.x, 639.5);
  EXPECT_DOUBLE_EQ(scaled.p2.y, 359.5);
}

}  // namespace
}  // namespace agronav

// Semantic lines and their two parameterizations.
//
// A line is stored as two endpoints in image pixels (x right, y down, origin
// top-left); lines produced here run border to border. The Deep Hough
// Transform sees the same line as a (theta, rho) bin relative to the image
// centre (algorithms.md, sections 1.5-1.7):
//
//   HoughGrid grid{{400, 400}, 100, 100};
//   HoughBin bin = LineToBin(Line{{300, 0}, {300, 399}}, grid);   // {0, 67}
//   std::optional<Line> back = BinToLine(0.0, 67.0, grid);        // x = 297
//
// The rounding rules (round half to even, then truncation; the left, right,
// top, bottom scan for border points) follow the reference bit for bit, so
// that labels and decoded lines match it pixel for pixel.
#pragma once

#include <optional>
#include <vector>

namespace agronav {

struct Point {
  double x = 0;
  double y = 0;
};

struct ImageSize {
  int width = 0;
  int height = 0;
};

struct Line {
  Point p1;
  Point p2;
};

struct ScoredLine {
  Line line;
  double score = 0;  // detector-specific confidence, larger is better
  // Where the line is a curved row's chord: points along the curve, top to
  // bottom (row_curve.hpp); empty for a straight line.
  std::vector<Point> points;
};

// The discretized Hough space of one image size.
struct HoughGrid {
  ImageSize image{400, 400};
  int numangle = 100;
  int numrho = 100;

  // Distance step in pixels: trunc(sqrt(H^2 + W^2) + 1) / (numrho - 1).
  double Irho() const;
  // Angle step in radians: pi / numangle.
  double Dtheta() const;
};

struct HoughBin {
  int theta = 0;  // in [0, numangle)
  int rho = 0;
};

// Direction angle of the segment in (-pi/2, pi/2]; -pi/2 for a vertical line
// (the reference's atan((y1 - y2) / (x1 - x2)) convention).
double DirectionAngle(const Line& line);

// The bin of a ground-truth line (section 1.5). theta clamps at numangle - 1.
HoughBin LineToBin(const Line& line, const HoughGrid& grid);

// The border-to-border line of a (possibly fractional) bin (section 1.6), or
// nothing when the line misses the image.
std::optional<Line> BinToLine(double theta_bin, double rho_bin, const HoughGrid& grid);

// The line through integer point (x, y) with direction angle `angle`, cut at
// the borders of an image of `size` (the reference's get_boundary_point).
std::optional<Line> BorderLine(int x, int y, double angle, ImageSize size);

// Maps a border-to-border line from one image size to another and re-extends
// it to the new borders (section 1.7).
std::optional<Line> RescaleLine(const Line& line, ImageSize from, ImageSize to);

// Maps a line between image sizes with pixel centres onto pixel centres
// (continuous; no rounding).
Line ScaleLine(const Line& line, ImageSize from, ImageSize to);

// x of the infinite line through `line` at row y; nothing for a horizontal line.
std::optional<double> XAtRow(const Line& line, double y);

// Intersection of the two infinite lines; nothing when they are parallel.
std::optional<Point> Intersection(const Line& a, const Line& b);

// Extends a segment in both directions to the image border (real-valued
// endpoints); nothing when the infinite line misses the image.
std::optional<Line> ClipToImage(const Line& line, ImageSize size);

}  // namespace agronav

#include "agronav/geometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace agronav {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Python's round(): half to even (the default FE_TONEAREST mode).
double RoundHalfEven(double v) { return std::nearbyint(v); }

// Python's int(): toward zero.
int Trunc(double v) { return static_cast<int>(v); }

}  // namespace

double HoughGrid::Irho() const {
  assert(numrho > 1);
  const double h = image.height;
  const double w = image.width;
  const int d = Trunc(std::sqrt(h * h + w * w) + 1);
  return static_cast<double>(d) / (numrho - 1);
}

double HoughGrid::Dtheta() const { return kPi / numangle; }

double DirectionAngle(const Line& line) {
  if (line.p1.x == line.p2.x) return -kPi / 2;
  return std::atan((line.p1.y - line.p2.y) / (line.p1.x - line.p2.x));
}

HoughBin LineToBin(const Line& line, const HoughGrid& grid) {
  const double half_w = grid.image.width / 2.0;
  const double half_h = grid.image.height / 2.0;
  const double phi = DirectionAngle(line);
  const double theta = phi + kPi / 2;
  double r;
  if (line.p1.x == line.p2.x) {
    r = line.p1.x - half_w;
  } else {
    const double k = std::tan(phi);
    r = ((line.p1.y - half_h) - k * (line.p1.x - half_w)) / std::sqrt(1 + k * k);
  }
  HoughBin bin;
  bin.rho = Trunc(RoundHalfEven(r / grid.Irho())) + grid.numrho / 2;
  bin.theta = Trunc(RoundHalfEven(theta / grid.Dtheta()));
  if (bin.theta >= grid.numangle) bin.theta = grid.numangle - 1;
  return bin;
}

std::optional<Line> BorderLine(int x, int y, double angle, ImageSize size) {
  const int h = size.height;
  const int w = size.width;
  if (angle == -kPi / 2) return Line{{double(x), 0.0}, {double(x), h - 1.0}};
  if (angle == 0.0) return Line{{0.0, double(y)}, {w - 1.0, double(y)}};

  // Candidates in the reference's order: left, right, top, bottom. The
  // expressions keep its operation order so that truncation agrees exactly.
  const double k = std::tan(angle);
  std::vector<Point> candidates;
  if (const double v = y - k * x; v >= 0 && v < h) candidates.push_back({0.0, double(Trunc(v))});
  if (const double v = k * (w - 1) + y - k * x; v >= 0 && v < h)
    candidates.push_back({w - 1.0, double(Trunc(v))});
  if (const double v = x - y / k; v >= 0 && v < w) candidates.push_back({double(Trunc(v)), 0.0});
  if (const double v = x - y / k + (h - 1) / k; v >= 0 && v < w)
    candidates.push_back({double(Trunc(v)), h - 1.0});
  if (candidates.empty()) return std::nullopt;

  Line out{candidates.front(), candidates.front()};
  for (size_t i = 1; i < candidates.size(); ++i) {
    if (candidates[i].x != out.p1.x || candidates[i].y != out.p1.y) {
      out.p2 = candidates[i];
      break;
    }
  }
  return out;
}

std::optional<Line> BinToLine(double theta_bin, double rho_bin, const HoughGrid& grid) {
  const double h = grid.image.height;
  const double w = grid.image.width;
  const double irho = grid.Irho();
  const double theta = theta_bin * grid.Dtheta();
  const double r = rho_bin - grid.numrho / 2;
  const double c = std::cos(theta) / irho;
  const double s = std::sin(theta) / irho;
  if (s == 0) {
    const int x = Trunc(RoundHalfEven(r / c + w / 2));
    // The reference returns such a line even off the image; we drop it.
    if (x < 0 || x >= grid.image.width) return std::nullopt;
    return Line{{double(x), 0.0}, {double(x), h - 1}};
  }
  const double angle = std::atan(-c / s);
  const int y_left = Trunc(RoundHalfEven(r / s + w * c / s / 2 + h / 2));
  return BorderLine(0, y_left, angle, grid.image);
}

std::optional<Line> RescaleLine(const Line& line, ImageSize from, ImageSize to) {
  const double sy = static_cast<double>(to.height) / from.height;
  const double sx = static_cast<double>(to.width) / from.width;
  const Line scaled{{double(Trunc(RoundHalfEven(line.p1.x * sx))), double(Trunc(RoundHalfEven(line.p1.y * sy)))},
                    {double(Trunc(RoundHalfEven(line.p2.x * sx))), double(Trunc(RoundHalfEven(line.p2.y * sy)))}};
  return BorderLine(Trunc(scaled.p1.x), Trunc(scaled.p1.y), DirectionAngle(scaled), to);
}

Line ScaleLine(const Line& line, ImageSize from, ImageSize to) {
  const double sx = static_cast<double>(to.width) / from.width;
  const double sy = static_cast<double>(to.height) / from.height;
  auto map = [&](Point p) { return Point{(p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5}; };
  return {map(line.p1), map(line.p2)};
}

std::optional<double> XAtRow(const Line& line, double y) {
  const double dy = line.p2.y - line.p1.y;
  if (dy == 0) return std::nullopt;
  return line.p1.x + (y - line.p1.y) * (line.p2.x - line.p1.x) / dy;
}

std::optional<Point> Intersection(const Line& a, const Line& b) {
  const double d1x = a.p2.x - a.p1.x, d1y = a.p2.y - a.p1.y;
  const double d2x = b.p2.x - b.p1.x, d2y = b.p2.y - b.p1.y;
  const double cross = d1x * d2y - d1y * d2x;
  const double scale = std::hypot(d1x, d1y) * std::hypot(d2x, d2y);
  if (scale == 0 || std::abs(cross) <= 1e-12 * scale) return std::nullopt;
  const double t = ((b.p1.x - a.p1.x) * d2y - (b.p1.y - a.p1.y) * d2x) / cross;
  return Point{a.p1.x + t * d1x, a.p1.y + t * d1y};
}

std::optional<Line> ClipToImage(const Line& line, ImageSize size) {
  // Liang-Barsky on the infinite line against [0, W-1] x [0, H-1].
  const double dx = line.p2.x - line.p1.x, dy = line.p2.y - line.p1.y;
  if (dx == 0 && dy == 0) return std::nullopt;
  double t0 = -1e300, t1 = 1e300;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {line.p1.x, size.width - 1 - line.p1.x, line.p1.y, size.height - 1 - line.p1.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return std::nullopt;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
  }
  if (t0 > t1) return std::nullopt;
  return Line{{line.p1.x + t0 * dx, line.p1.y + t0 * dy}, {line.p1.x + t1 * dx, line.p1.y + t1 * dy}};
}

}  // namespace agronav

#include "agronav/annotate.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/horizon.hpp"

namespace agronav {
namespace {

const cv::Scalar kCyan(255, 255, 0);
const cv::Scalar kYellow(0, 255, 255);
const cv::Scalar kRed(0, 0, 255);
const cv::Scalar kWhite(255, 255, 255);

cv::Point ToPixel(Point p) { return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}; }

void DrawLine(cv::Mat& image, const Line& line, const cv::Scalar& colour, int thickness) {
  cv::line(image, ToPixel(line.p1), ToPixel(line.p2), colour, thickness, cv::LINE_AA);
}

void DrawText(cv::Mat& image, const std::string& text, int row, const cv::Scalar& colour) {
  const double scale = std::max(0.4, image.cols / 1400.0);
  const int thickness = std::max(1, static_cast<int>(scale * 1.5));
  int baseline = 0;
  const cv::Size box = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  const int line_height = box.height + baseline + 6;
  const cv::Point origin(6, 4 + line_height * (row + 1) - baseline - 3);
  cv::rectangle(image, cv::Point(2, 4 + line_height * row), cv::Point(10 + box.width, 4 + line_height * (row + 1)),
                cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

// The part of a line on the ground: from its lower end up to the horizon
// (a line on the ground never reaches above it).
Line BelowHorizon(const Line& line, const std::optional<Line>& horizon) {
  if (!horizon) return line;
  const Point& low = line.p1.y >= line.p2.y ? line.p1 : line.p2;
  const Point& high = line.p1.y >= line.p2.y ? line.p2 : line.p1;
  // Heights above the horizon (negative below) of both ends; the cut where it is 0.
  auto above = [&](const Point& p) { return HorizonRowAt(*horizon, p.x) - p.y; };
  const double a = above(low), b = above(high);
  if (b <= 0 || a >= 0) return line;  // wholly below, or nothing below to keep
  const double t = a / (a - b);
  return {low, {low.x + t * (high.x - low.x), low.y + t * (high.y - low.y)}};
}

}  // namespace

cv::Mat DrawResult(const FrameResult& result) {
  cv::Mat image = result.overlay.clone();
  const int longest = std::max(image.cols, image.rows);
  // The reference draws lines trunc(0.01 * max(h, w)) thick.
  const int thin = std::max(1, longest / 100);
  if (result.horizon) {  // dashed: no line on the ground is drawn above it
    const Line& h = *result.horizon;
    constexpr int kDashes = 24;
    for (int i = 0; i < kDashes; ++i) {
      const double a = i / double(kDashes), b = (i + 0.5) / kDashes;
      DrawLine(image, {{h.p1.x + a * (h.p2.x - h.p1.x), h.p1.y + a * (h.p2.y - h.p1.y)},
                       {h.p1.x + b * (h.p2.x - h.p1.x), h.p1.y + b * (h.p2.y - h.p1.y)}},
               kWhite, std::max(1, thin / 2));
    }
  }
  for (const ScoredLine& l : result.lines) {
    if (l.points.size() < 2) {
      DrawLine(image, BelowHorizon(l.line, result.horizon), kCyan, thin);
      continue;
    }
    std::vector<cv::Point> curve;  // a curved row: its curve instead of the chord
    for (const Point& p : l.points) curve.push_back(ToPixel(p));
    cv::polylines(image, curve, false, kCyan, thin, cv::LINE_AA);
  }

  const LaneEstimate& lane = result.lane;
  if (lane.lane) {
    DrawLine(image, BelowHorizon(lane.lane->left, result.horizon), kYellow, 2 * thin);
    DrawLine(image, BelowHorizon(lane.lane->right, result.horizon), kYellow, 2 * thin);
  }
  if (lane.centerline.size() >= 2) {
    std::vector<cv::Point> points;
    for (const Point& p : lane.centerline) points.push_back(ToPixel(p));
    cv::polylines(image, points, false, kRed, std::max(2, longest / 64), cv::LINE_AA);
  }

  if (lane.status == LaneStatus::kOk) {
    const Steering& s = *lane.steering;
    DrawText(image, fmt::format("LANE  offset {:+.0f} px ({:+.3f})  heading {:+.1f} deg", s.offset_px, s.offset,
                                s.heading_deg),
             0, cv::Scalar(0, 255, 0));
  } else {
    DrawText(image, "NO LANE / STOP: " + lane.reason, 0, cv::Scalar(0, 0, 255));
  }
  DrawText(image,
           fmt::format("{} {} lines  seg {:.1f} ms  lines {:.1f} ms  total {:.1f} ms", result.lines.size(),
                       result.line_kind, result.timing.segmentation_ms, result.timing.lines_ms,
                       result.timing.total_ms),
           1, cv::Scalar(255, 255, 255));
  return image;
}

cv::Mat DrawState(const NavState& state) {
  if (state.frame.overlay.empty()) return {};  // no frame (Navigator::Missing): nothing to draw on
  cv::Mat image = DrawResult(state.frame);
  // The corridor the stops read: orange, red when it holds a hazard.
  if (state.corridor) {
    std::vector<cv::Point> corners;
    for (const Point& p : state.corridor->corners)
      corners.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    const bool hazard = state.path && (state.path->human || state.path->vehicle);
    cv::polylines(image, corners, true, hazard ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 140, 255),
                  std::max(1, image.cols / 320), cv::LINE_AA);
  }
  const TrackedSteering& t = state.tracked;
  const std::string decision =
      ToString(state.state) + (state.stop_reason ? ": " + ToString(*state.stop_reason) : std::string());
  const cv::Scalar colour = state.state == DriveState::kStop    ? cv::Scalar(0, 0, 255)
                            : state.state == DriveState::kCoast ? cv::Scalar(0, 200, 255)
                                                                : cv::Scalar(0, 255, 0);
  if (!t.steering) {
    DrawText(image, fmt::format("{}  track {}: {}", decision, ToString(t.state), t.reason), 2, colour);
    return image;
  }
  const Steering& s = *t.steering;
  const std::string ground =
      state.ground ? fmt::format("  ground {:+.3f} m {:+.1f} deg", state.ground->offset_m, state.ground->heading_deg) : "";
  DrawText(image, fmt::format("{}  track {} offset {:+.3f} (+-{:.3f}) heading {:+.1f} deg{}  t {:.2f} s", decision,
                              ToString(t.state), s.offset, t.offset_std, s.heading_deg, ground, state.timestamp_s),
           2, colour);
  // The tracked lane centre at the bottom row: a triangle pointing up.
  const int size = std::max(6, image.cols / 60);
  const int x = static_cast<int>(std::lround(image.cols / 2.0 + s.offset * image.cols));
  const int y = image.rows - 1;
  const std::vector<cv::Point> marker = {{x, y - 2 * size}, {x - size, y}, {x + size, y}};
  cv::fillConvexPoly(image, marker, cv::Scalar(0, 255, 0), cv::LINE_AA);
  return image;
}

}  // namespace agronav

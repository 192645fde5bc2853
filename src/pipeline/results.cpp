#include "agronav/results.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

namespace agronav {
namespace {

using nlohmann::json;

// Values are rounded to what they mean (0.01 px, 0.001 ms) so that records
// stay short; full double precision would only add noise digits.
double Round(double v, double unit) { return std::round(v / unit) * unit; }
constexpr double kPixel = 0.01;

json LineJson(const Line& line) {
  return {{"x1", Round(line.p1.x, kPixel)},
          {"y1", Round(line.p1.y, kPixel)},
          {"x2", Round(line.p2.x, kPixel)},
          {"y2", Round(line.p2.y, kPixel)}};
}

json BaseRecord(const std::string& source, long long frame, ImageSize size) {
  return {{"source", source}, {"frame", frame}, {"width", size.width}, {"height", size.height}};
}

}  // namespace

std::string ResultRecordJson(const std::string& source, long long frame, const FrameResult& result) {
  json record = BaseRecord(source, frame, result.size);
  const LaneEstimate& lane = result.lane;
  const bool ok = lane.status == LaneStatus::kOk;
  record["status"] = ok ? "ok" : "no_lane";
  record["reason"] = ok ? json(nullptr) : json(lane.reason);
  record["line_kind"] = result.line_kind;
  json lines = json::array();
  for (const ScoredLine& l : result.lines) {
    json entry = LineJson(l.line);
    entry["score"] = Round(l.score, 1e-4);
    lines.push_back(entry);
  }
  record["lines"] = lines;
  record["lane"] = lane.lane ? json{{"left", LineJson(lane.lane->left)}, {"right", LineJson(lane.lane->right)}}
                             : json(nullptr);
  if (ok) {
    json points = json::array();
    for (const Point& p : lane.centerline) points.push_back({Round(p.x, kPixel), Round(p.y, kPixel)});
    record["centerline"] = {{"points", points}};
    record["steering"] = {{"offset_px", Round(lane.steering->offset_px, kPixel)},
                          {"offset", Round(lane.steering->offset, 1e-6)},
                          {"heading_deg", Round(lane.steering->heading_deg, 1e-3)}};
  } else {
    record["centerline"] = nullptr;
    record["steering"] = nullptr;
  }
  record["timing_ms"] = {{"segmentation", Round(result.timing.segmentation_ms, 1e-3)},
                         {"lines", Round(result.timing.lines_ms, 1e-3)},
                         {"total", Round(result.timing.total_ms, 1e-3)}};
  return record.dump();
}

std::string ErrorRecordJson(const std::string& source, long long frame, const std::string& reason) {
  json record = BaseRecord(source, frame, {0, 0});
  record["status"] = "error";
  record["reason"] = reason;
  record["line_kind"] = nullptr;
  record["lines"] = json::array();
  record["lane"] = nullptr;
  record["centerline"] = nullptr;
  record["steering"] = nullptr;
  record["timing_ms"] = nullptr;
  return record.dump();
}

}  // namespace agronav

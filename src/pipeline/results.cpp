#include "agronav/results.hpp"

#include <nlohmann/json.hpp>

namespace agronav {
namespace {

using nlohmann::json;

json LineJson(const Line& line) {
  return {{"x1", line.p1.x}, {"y1", line.p1.y}, {"x2", line.p2.x}, {"y2", line.p2.y}};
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
    entry["score"] = l.score;
    lines.push_back(entry);
  }
  record["lines"] = lines;
  record["lane"] = lane.lane ? json{{"left", LineJson(lane.lane->left)}, {"right", LineJson(lane.lane->right)}}
                             : json(nullptr);
  if (ok) {
    json points = json::array();
    for (const Point& p : lane.centerline) points.push_back({p.x, p.y});
    record["centerline"] = {{"points", points}};
    record["steering"] = {{"offset_px", lane.steering->offset_px},
                          {"offset", lane.steering->offset},
                          {"heading_deg", lane.steering->heading_deg}};
  } else {
    record["centerline"] = nullptr;
    record["steering"] = nullptr;
  }
  record["timing_ms"] = {{"segmentation", result.timing.segmentation_ms},
                         {"lines", result.timing.lines_ms},
                         {"total", result.timing.total_ms}};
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

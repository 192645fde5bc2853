#include "agronav/results.hpp"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "agronav/error.hpp"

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

json SteeringJson(const std::optional<Steering>& steering) {
  if (!steering) return nullptr;
  return {{"offset_px", Round(steering->offset_px, kPixel)},
          {"offset", Round(steering->offset, 1e-6)},
          {"heading_deg", Round(steering->heading_deg, 1e-3)}};
}

json FrameRecord(const std::string& source, long long frame, const FrameResult& result) {
  json record = BaseRecord(source, frame, result.size);
  const LaneEstimate& lane = result.lane;
  const bool ok = lane.status == LaneStatus::kOk;
  record["method"] = ToString(result.method);
  record["status"] = ok ? "ok" : "no_lane";
  record["reason"] = ok ? json(nullptr) : json(lane.reason);
  record["line_kind"] = result.line_kind;
  record["line_source"] = result.line_source;
  json lines = json::array();
  for (const ScoredLine& l : result.lines) {
    json entry = LineJson(l.line);
    entry["score"] = Round(l.score, 1e-4);
    if (!l.points.empty()) {
      json points = json::array();
      for (const Point& p : l.points) points.push_back({Round(p.x, kPixel), Round(p.y, kPixel)});
      entry["points"] = points;
    }
    lines.push_back(entry);
  }
  record["lines"] = lines;
  record["horizon"] = result.horizon ? LineJson(*result.horizon) : json(nullptr);
  record["lane"] = lane.lane ? json{{"left", LineJson(lane.lane->left)}, {"right", LineJson(lane.lane->right)}}
                             : json(nullptr);
  if (ok) {
    json points = json::array();
    for (const Point& p : lane.centerline) points.push_back({Round(p.x, kPixel), Round(p.y, kPixel)});
    record["centerline"] = {{"points", points}};
    record["steering"] = SteeringJson(lane.steering);
  } else {
    record["centerline"] = nullptr;
    record["steering"] = nullptr;
  }
  record["timing_ms"] = {{"segmentation", Round(result.timing.segmentation_ms, 1e-3)},
                         {"lines", Round(result.timing.lines_ms, 1e-3)},
                         {"total", Round(result.timing.total_ms, 1e-3)}};
  return record;
}

}  // namespace

std::string ResultRecordJson(const std::string& source, long long frame, const FrameResult& result) {
  return FrameRecord(source, frame, result).dump();
}

std::string ResultRecordJson(const std::string& source, long long frame, const NavState& state) {
  json record = FrameRecord(source, frame, state.frame);
  record["t"] = Round(state.timestamp_s, 1e-6);
  record["state"] = ToString(state.state);
  record["stop_reason"] = state.stop_reason ? json(ToString(*state.stop_reason)) : json(nullptr);
  const TrackedSteering& t = state.tracked;
  json tracking = {{"state", ToString(t.state)},
                   {"reason", t.reason.empty() ? json(nullptr) : json(t.reason)},
                   {"confidence", Round(t.confidence, 1e-4)},
                   {"missed_rows", state.missed_rows}};
  if (t.steering) {
    tracking["offset_px"] = Round(t.steering->offset_px, kPixel);
    tracking["offset"] = Round(t.steering->offset, 1e-6);
    tracking["heading_deg"] = Round(t.steering->heading_deg, 1e-3);
    tracking["offset_std"] = Round(t.offset_std, 1e-6);
    tracking["heading_std_deg"] = Round(t.heading_std_deg, 1e-3);
  }
  record["tracking"] = tracking;
  record["ground"] = state.ground ? json{{"cross_track_m", Round(state.ground->offset_m, 1e-4)},
                                         {"heading_deg", Round(state.ground->heading_deg, 1e-3)}}
                                  : json(nullptr);
  return record.dump();
}

std::string ErrorRecordJson(const std::string& source, long long frame, const std::string& reason) {
  json record = BaseRecord(source, frame, {0, 0});
  record["status"] = "error";
  record["reason"] = reason;
  record["line_kind"] = nullptr;
  record["line_source"] = nullptr;
  record["lines"] = json::array();
  record["horizon"] = nullptr;
  record["lane"] = nullptr;
  record["centerline"] = nullptr;
  record["steering"] = nullptr;
  record["timing_ms"] = nullptr;
  return record.dump();
}

}  // namespace agronav

namespace agronav {
namespace {

Line LineFromJson(const nlohmann::json& j) {
  return Line{{j.at("x1").get<double>(), j.at("y1").get<double>()}, {j.at("x2").get<double>(), j.at("y2").get<double>()}};
}

}  // namespace

std::vector<ResultRecord> ReadResultRecords(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open predictions");
  std::vector<ResultRecord> records;
  int number = 0;
  for (std::string text; std::getline(in, text);) {
    ++number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    try {
      const nlohmann::json j = nlohmann::json::parse(text);
      ResultRecord r;
      r.source = j.at("source").get<std::string>();
      r.frame = j.at("frame").get<long long>();
      r.status = j.at("status").get<std::string>();
      if (r.status != "ok" && r.status != "no_lane" && r.status != "error")
        throw InputError(where + ": status '" + r.status + "' is not ok, no_lane or error");
      for (const auto& l : j.at("lines")) r.lines.push_back(LineFromJson(l));
      if (const auto& s = j.at("steering"); !s.is_null())
        r.steering = Steering{s.at("offset_px").get<double>(), s.at("offset").get<double>(),
                              s.at("heading_deg").get<double>()};
      records.push_back(std::move(r));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where + ": malformed record (" + e.what() + ")");
    }
  }
  return records;
}

}  // namespace agronav

#include "run_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "agronav/cpu_isa.hpp"
#include "agronav/html_report.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr size_t kMaxPoints = 20000;  // then every other point goes, the stride doubles
constexpr size_t kMaxStates = 5000;
constexpr size_t kMaxPictures = 6;
constexpr size_t kMaxListed = 50;
const double kNaN = std::nan("");

std::string StateLabel(const NavState& s) {
  return s.state == DriveState::kStop && s.stop_reason ? "stop: " + ToString(*s.stop_reason) : ToString(s.state);
}

const std::vector<std::pair<std::string, std::string>> kStateColours = {
    {"follow", "#2ca02c"},          {"coast", "#ff7f0e"},           {"stop: human in path", "#d62728"},
    {"stop: vehicle in path", "#9467bd"}, {"stop: end of row", "#8c564b"}, {"stop: lane lost", "#7f7f7f"},
    {"stop: no frames", "#222222"}};

double OffsetOf(const std::optional<Steering>& s) { return s ? s->offset : kNaN; }
double HeadingOf(const std::optional<Steering>& s) { return s ? s->heading_deg : kNaN; }

std::string Percent(long long part, long long whole) {
  return whole > 0 ? fmt::format("{} ({:.1f}%)", part, 100.0 * static_cast<double>(part) / static_cast<double>(whole))
                   : std::to_string(part);
}

}  // namespace

RunReport::RunReport(bool over_time) : over_time_(over_time) {}

bool RunReport::WantsPicture(const NavState& state) const {
  if (pictures_.size() >= kMaxPictures) return false;
  if (pictures_.empty()) return true;
  const bool was_stopped = !states_.empty() && states_.back().rfind("stop", 0) == 0;
  return state.state == DriveState::kStop && !(over_time_ && was_stopped);
}

void RunReport::AddState(double x, const NavState& state) {
  last_x_ = x;
  if (!over_time_) return;  // stills have no course over time
  const std::string label = StateLabel(state);
  if (!states_.empty() && states_.back() == label) return;
  if (state.state == DriveState::kStop && state.stop_reason) {
    const std::string reason = ToString(*state.stop_reason);
    auto it = std::find_if(stops_.begin(), stops_.end(), [&](const auto& e) { return e.first == reason; });
    if (it == stops_.end()) stops_.emplace_back(reason, 1);
    else ++it->second;
  }
  if (states_.size() >= kMaxStates) {
    states_truncated_ = true;
    return;
  }
  state_starts_.push_back(x);
  states_.push_back(label);
}

void RunReport::AddPoint(const Point& point) {
  if (seen_++ % stride_ != 0) return;
  points_.push_back(point);
  if (points_.size() < kMaxPoints) return;
  for (size_t i = 0; i < points_.size() / 2; ++i) points_[i] = points_[2 * i];
  points_.resize(points_.size() / 2);
  stride_ *= 2;
}

void RunReport::AddFrame(const std::string& source, long long index, const NavState& state, const cv::Mat& picture) {
  const double x = over_time_ ? state.timestamp_s : static_cast<double>(seen_);
  AddPoint({x, OffsetOf(state.frame.lane.steering), OffsetOf(state.tracked.steering),
            HeadingOf(state.frame.lane.steering), HeadingOf(state.tracked.steering), state.tracked.confidence,
            state.ground ? state.ground->offset_m : kNaN, state.frame.timing.total_ms});
  has_ground_ = has_ground_ || state.ground.has_value();
  if (state.frame.lane.status != LaneStatus::kOk && ++no_lane_count_ <= static_cast<long long>(kMaxListed))
    no_lane_.push_back(source);
  if (!picture.empty()) {  // drawn because WantsPicture said so
    const std::string when = over_time_ ? fmt::format("t = {:.2f} s", state.timestamp_s) : source;
    pictures_.push_back({picture.clone(), fmt::format("frame {}, {}: {}", index, when, StateLabel(state))});
  }
  AddState(x, state);
}

void RunReport::AddMissing(const NavState& state) { AddState(state.timestamp_s, state); }

void RunReport::Write(const std::string& path, const RunSummary& summary, const std::string& input,
                      const Navigator& navigator) const {
  const PipelineOptions& pipeline = navigator.pipeline().options();
  HtmlReport page("agronav run: " + fs::path(input).filename().string());
  std::string method = ToString(pipeline.method);
  if (pipeline.RunsFusedModel()) method += ", model " + (pipeline.model.empty() ? DefaultModelPath() : pipeline.model);
  long long stop_count = 0;
  std::string reasons;
  for (const auto& [reason, n] : stops_) {
    stop_count += n;
    reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", reason, n);
  }
  page.AddSummary({{"input", input},
                   {"method", method},
                   {"tracking", over_time_ ? "over time (" + ToString(navigator.options().tracking) + ")"
                                           : "each image on its own"},
                   {"frames", std::to_string(summary.frames)},
                   {"lane found", Percent(summary.ok, summary.processed())},
                   {"no lane", Percent(summary.no_lane, summary.processed())},
                   {"unreadable", std::to_string(summary.errors)}});
  if (over_time_)
    page.AddSummary({{"stops begun", reasons.empty() ? "0" : fmt::format("{} ({})", stop_count, reasons)}});
  if (over_time_ && !points_.empty())
    page.AddSummary({{"duration", fmt::format("{:.1f} s", last_x_ - points_.front().x)}});
  if (const auto& d = summary.steadiness; d && d->frames > 0) {
    page.AddSummary({{"drive states", fmt::format("follow {}, coast {}, stop {}; {} changes ({:.1f} per 100 frames)",
                                                  Percent(d->follow, d->frames), Percent(d->coast, d->frames),
                                                  Percent(d->stop, d->frames), d->state_changes,
                                                  d->StateChangesPer100Frames())}});
    const ChangeStats& h = d->tracked_heading_change_deg;
    const ChangeStats& f = d->frame_heading_change_deg;
    if (h.count > 0)
      page.AddSummary({{"heading change, frame to frame",
                        fmt::format("tracked p50 {:.2f} / p95 {:.2f} / max {:.2f} deg; each frame's own p50 {:.2f} / "
                                    "p95 {:.2f} deg",
                                    h.p50, h.p95, h.max, f.p50, f.p95)}});
  }
  if (summary.dropped || summary.no_frame_stops)
    page.AddSummary({{"camera", fmt::format("{} frames dropped for newer ones, {} silences", summary.dropped,
                                            summary.no_frame_stops)}});
  const StageTiming& m = summary.median;
  page.AddSummary({{"median time per frame",
                    fmt::format("{:.1f} ms ({:.1f} FPS): segmentation {:.1f} ms, lines {:.1f} ms", m.total_ms,
                                m.total_ms > 0 ? 1000 / m.total_ms : 0.0, m.segmentation_ms, m.lines_ms)},
                   {"CPU", IsaReport()}});
  if (!summary.end_note.empty()) page.AddSummary({{"end", summary.end_note}});

  page.AddSection("Files");
  page.AddLink("results.jsonl (one record per frame)", fs::path(summary.results_path).filename().string());
  page.AddLink("summary.json", "summary.json");
  if (!summary.annotated_path.empty())
    page.AddLink("annotated frames", fs::path(summary.annotated_path).filename().string());

  auto column = [&](double Point::*field) {
    std::vector<double> v;
    for (const Point& p : points_) v.push_back(p.*field);
    return v;
  };
  const std::vector<double> x = column(&Point::x);
  const std::string x_label = over_time_ ? "time (s)" : "image";
  page.AddSection(over_time_ ? "Over time" : "Per image");
  if (stride_ > 1) page.AddText(fmt::format("The curves show one frame in {}.", stride_));
  std::vector<ChartSeries> offset = {{"frame", x, column(&Point::frame_offset), true}};
  std::vector<ChartSeries> heading = {{"frame", x, column(&Point::frame_heading), true}};
  if (over_time_) {
    offset.push_back({"tracked", x, column(&Point::tracked_offset)});
    heading.push_back({"tracked", x, column(&Point::tracked_heading)});
  }
  page.AddFigure(LineChart{"Lateral offset of the lane centre (share of the image width; + right)", x_label,
                           "offset", offset, {}, {}, {0}});
  page.AddFigure(LineChart{"Heading of the centerline (degrees)", x_label, "heading (deg)", heading, {}, {}, {0}});
  if (over_time_) {
    StateTimeline timeline{"Drive state", x_label, state_starts_, states_, last_x_, kStateColours};
    page.AddFigure(timeline);
    if (states_truncated_) page.AddText(fmt::format("Only the first {} state changes are drawn.", kMaxStates));
    page.AddFigure(LineChart{"Tracking confidence", x_label, "confidence",
                             {{"confidence", x, column(&Point::confidence)}}, 0.0, 1.0, {}});
  }
  if (has_ground_)
    page.AddFigure(LineChart{"Cross-track error on the ground (m)", x_label, "metres",
                             {{"cross-track", x, column(&Point::cross_track_m)}}, {}, {}, {0}});
  page.AddFigure(LineChart{"Processing time per frame (ms)", x_label, "ms",
                           {{"total", x, column(&Point::total_ms), !over_time_}}, 0.0, {}, {}});

  if (!pictures_.empty()) {
    page.AddSection("Key frames");
    for (const Picture& p : pictures_) page.AddPicture(p.image, p.caption, 640);
  }
  if (!over_time_ && !no_lane_.empty()) {
    page.AddSection(fmt::format("Images without a lane ({})", no_lane_count_));
    std::vector<std::vector<std::string>> rows;
    for (const std::string& s : no_lane_) rows.push_back({s});
    page.AddTable({"image"}, rows);
  }
  if (!summary.error_messages.empty()) {
    page.AddSection(fmt::format("Unreadable frames ({})", summary.errors));
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < std::min(kMaxListed, summary.error_messages.size()); ++i)
      rows.push_back({summary.error_messages[i]});
    page.AddTable({"reason"}, rows);
  }
  page.Write(path);
}

}  // namespace agronav

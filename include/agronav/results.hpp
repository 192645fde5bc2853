// The per-frame JSONL record, the contract that evaluation and other tools
// read (documented in the README):
//
// {"source", "frame", "width", "height", "status": "ok"|"no_lane"|"error",
//  "reason", "line_kind": "boundary"|"row", "line_source": "network"|"vegetation"|"structure",
//  "lines": [{"x1","y1","x2","y2","score"}],
//  "horizon": {"x1","y1","x2","y2"}|null (where the classes show the sky),
//  "lane": {"left": {...}, "right": {...}}|null, "centerline": {"points": [[x, y]]}|null,
//  "steering": {"offset_px", "offset", "heading_deg"}|null,
//  "timing_ms": {"segmentation", "lines", "total"}}
// and, from a navigator (agronav run), "t", "state", "stop_reason", "tracking"
// and "ground" (below).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "agronav/navigator.hpp"
#include "agronav/pipeline.hpp"

namespace agronav {

// One line of JSON (no trailing newline) for a processed frame.
std::string ResultRecordJson(const std::string& source, long long frame, const FrameResult& result);
// The same for a navigator's frame, with "t" (seconds), "state":
// "follow"|"coast"|"stop", "stop_reason": null|"human in path"|"vehicle in
// path"|"end of row"|"lane lost"|"no frames", "tracking": {"state":
// "searching"|"tracking"|"coasting"|"lost", "reason", "confidence", and with
// a track "offset_px", "offset", "heading_deg", "offset_std",
// "heading_std_deg"} (the steering to follow; "steering" is the frame's own),
// and "ground": {"cross_track_m", "heading_deg"}|null (the tracked lane on
// the ground; null without a calibrated camera or a lane).
std::string ResultRecordJson(const std::string& source, long long frame, const NavState& state);

// The record of a frame that could not be processed (status "error").
std::string ErrorRecordJson(const std::string& source, long long frame, const std::string& reason);

}  // namespace agronav

namespace agronav {

// A record read back from results.jsonl.
struct ResultRecord {
  std::string source;
  long long frame = 0;
  std::string status;  // ok, no_lane, error
  std::vector<Line> lines;
  std::optional<Steering> steering;
};

// Reads every record; a malformed line throws InputError naming the file,
// the line number and the field.
std::vector<ResultRecord> ReadResultRecords(const std::string& path);

}  // namespace agronav

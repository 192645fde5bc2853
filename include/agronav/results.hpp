// The per-frame JSONL record, the contract that evaluation and other tools
// read (documented in the README):
//
// {"source", "frame", "width", "height", "status": "ok"|"no_lane"|"error",
//  "reason", "line_kind": "boundary"|"row", "lines": [{"x1","y1","x2","y2","score"}],
//  "lane": {"left": {...}, "right": {...}}|null, "centerline": {"points": [[x, y]]}|null,
//  "steering": {"offset_px", "offset", "heading_deg"}|null,
//  "timing_ms": {"segmentation", "lines", "total"}}
#pragma once

#include <string>

#include "agronav/pipeline.hpp"

namespace agronav {

// One line of JSON (no trailing newline) for a processed frame.
std::string ResultRecordJson(const std::string& source, long long frame, const FrameResult& result);

// The record of a frame that could not be processed (status "error").
std::string ErrorRecordJson(const std::string& source, long long frame, const std::string& reason);

}  // namespace agronav

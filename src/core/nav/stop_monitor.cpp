// The stop decision over time (stops.hpp).
#include "agronav/stops.hpp"

namespace agronav {

std::string ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kHumanInPath: return "human in path";
    case StopReason::kVehicleInPath: return "vehicle in path";
    case StopReason::kEndOfRow: return "end of row";
    case StopReason::kLaneLost: return "lane lost";
    case StopReason::kNoFrames: return "no frames";
  }
  return "?";
}

StopMonitor::StopMonitor(StopOptions options) : options_(options) { options_.Validate(); }

void StopMonitor::Reset() { *this = StopMonitor(options_); }

void StopMonitor::Hazard::Update(bool seen, double t, const StopOptions& o) {
  if (seen) {
    ++frames;
    last_seen_s = t;
    if (frames >= o.hazard_frames) active = true;
    return;
  }
  frames = 0;
  if (active && t - last_seen_s >= o.clear_s) active = false;
}

std::optional<StopReason> StopMonitor::Update(double timestamp_s, const std::optional<PathObservation>& observation,
                                              bool lane_lost) {
  if (options_.enabled) {
    human_.Update(observation && observation->human, timestamp_s, options_);
    vehicle_.Update(observation && observation->vehicle, timestamp_s, options_);
    row_end_frames_ = observation && observation->rows_end ? row_end_frames_ + 1 : 0;
    if (row_end_frames_ >= options_.row_end_frames) end_of_row_ = true;
    // People first: the most urgent reason is the one reported.
    if (human_.active) return StopReason::kHumanInPath;
    if (vehicle_.active) return StopReason::kVehicleInPath;
    if (end_of_row_) return StopReason::kEndOfRow;
  }
  if (lane_lost) return StopReason::kLaneLost;
  return std::nullopt;
}

}  // namespace agronav

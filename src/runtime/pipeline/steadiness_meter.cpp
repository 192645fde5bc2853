#include "steadiness_meter.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace agronav {

SteadinessMeter::SteadinessMeter(size_t frames)
    : frames_(frames), tracked_heading_(frames), tracked_offset_(frames), frame_heading_(frames) {
  assert(frames > 0);
}

ChangeStats SteadinessMeter::Stats(const Ring<double>& changes) {
  ChangeStats s;
  if (changes.values().empty()) return s;
  std::vector<double> sorted = changes.values();
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&](double p) {
    const size_t r = static_cast<size_t>(std::ceil(p * static_cast<double>(sorted.size())));
    return sorted[std::max<size_t>(r, 1) - 1];
  };
  s.count = static_cast<long long>(sorted.size());
  s.p50 = rank(0.5);
  s.p95 = rank(0.95);
  s.max = sorted.back();
  return s;
}

void SteadinessMeter::AddChange(std::optional<double>& last, std::optional<double> now, Ring<double>& changes) {
  if (last && now) changes.Add(std::abs(*now - *last));
  last = now;
}

void SteadinessMeter::Add(const NavState& state) {
  frames_.Add({state.state, last_state_ && *last_state_ != state.state});
  last_state_ = state.state;
  const auto& tracked = state.tracked.steering;
  const auto& frame = state.frame.lane.steering;
  AddChange(last_tracked_heading_, tracked ? std::optional<double>(tracked->heading_deg) : std::nullopt, tracked_heading_);
  AddChange(last_tracked_offset_, tracked ? std::optional<double>(tracked->offset) : std::nullopt, tracked_offset_);
  AddChange(last_frame_heading_, frame ? std::optional<double>(frame->heading_deg) : std::nullopt, frame_heading_);
}

DriveSteadiness SteadinessMeter::Result() const {
  DriveSteadiness d;
  d.frames = static_cast<long long>(frames_.values().size());
  for (const Frame& f : frames_.values()) {
    (f.state == DriveState::kFollow ? d.follow : f.state == DriveState::kCoast ? d.coast : d.stop) += 1;
    d.state_changes += f.changed;
  }
  d.tracked_heading_change_deg = Stats(tracked_heading_);
  d.tracked_offset_change = Stats(tracked_offset_);
  d.frame_heading_change_deg = Stats(frame_heading_);
  return d;
}

}  // namespace agronav

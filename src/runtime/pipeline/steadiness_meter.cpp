#include "steadiness_meter.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace agronav {

SteadinessMeter::SteadinessMeter(size_t frames)
    : frames_(frames), tracked_heading_(frames), tracked_offset_(frames), frame_heading_(frames) {
  assert(frames > 0);
}

void SteadinessMeter::Ring::Add(double value) {
  if (values_.size() < size_) {
    values_.push_back(value);
    return;
  }
  values_[next_] = value;
  next_ = (next_ + 1) % size_;
}

ChangeStats SteadinessMeter::Ring::Stats() const {
  ChangeStats s;
  if (values_.empty()) return s;
  std::vector<double> sorted = values_;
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

void SteadinessMeter::AddChange(std::optional<double>& last, std::optional<double> now, Ring& changes) {
  if (last && now) changes.Add(std::abs(*now - *last));
  last = now;
}

void SteadinessMeter::Add(const NavState& state) {
  const bool changed = last_state_ && *last_state_ != state.state;
  last_state_ = state.state;
  if (states_.size() < frames_) {
    states_.push_back(state.state);
    changed_.push_back(changed);
  } else {
    states_[next_state_] = state.state;
    changed_[next_state_] = changed;
    next_state_ = (next_state_ + 1) % frames_;
  }
  const auto& tracked = state.tracked.steering;
  const auto& frame = state.frame.lane.steering;
  AddChange(last_tracked_heading_, tracked ? std::optional<double>(tracked->heading_deg) : std::nullopt, tracked_heading_);
  AddChange(last_tracked_offset_, tracked ? std::optional<double>(tracked->offset) : std::nullopt, tracked_offset_);
  AddChange(last_frame_heading_, frame ? std::optional<double>(frame->heading_deg) : std::nullopt, frame_heading_);
}

DriveSteadiness SteadinessMeter::Result() const {
  DriveSteadiness d;
  d.frames = static_cast<long long>(states_.size());
  for (size_t i = 0; i < states_.size(); ++i) {
    (states_[i] == DriveState::kFollow ? d.follow : states_[i] == DriveState::kCoast ? d.coast : d.stop) += 1;
    d.state_changes += changed_[i];
  }
  d.tracked_heading_change_deg = tracked_heading_.Stats();
  d.tracked_offset_change = tracked_offset_.Stats();
  d.frame_heading_change_deg = frame_heading_.Stats();
  return d;
}

}  // namespace agronav

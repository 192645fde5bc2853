#include "agronav/lane_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

// Share of each accepted frame's lane width in the track's width.
constexpr double kWidthSmoothing = 0.2;

}  // namespace

void LaneTrackerOptions::Validate() const {
  const auto positive = [](const char* field, double value) {
    if (!(value > 0)) throw ConfigError(fmt::format("tracking.{} = {}: must be > 0", field, value));
  };
  positive("offset_noise", offset_noise);
  positive("heading_noise_deg", heading_noise_deg);
  positive("offset_acceleration", offset_acceleration);
  positive("heading_acceleration_deg", heading_acceleration_deg);
  positive("gate", gate);
  if (!(coast_s >= 0)) throw ConfigError(fmt::format("tracking.coast_s = {}: must be >= 0", coast_s));
  if (reacquire_frames < 1)
    throw ConfigError(fmt::format("tracking.reacquire_frames = {}: must be >= 1", reacquire_frames));
  if (!(width_tolerance >= 0 && width_tolerance < 1))
    throw ConfigError(fmt::format("tracking.width_tolerance = {}: must be in [0, 1)", width_tolerance));
  for (const auto& [kind, tolerance] : kind_width_tolerance)
    if (!(tolerance >= 0 && tolerance < 1))
      throw ConfigError(fmt::format("tracking.kind_width_tolerance.{} = {}: must be in [0, 1)", kind, tolerance));
  if (!(lane_margin >= 0 && lane_margin <= 1))
    throw ConfigError(fmt::format("tracking.lane_margin = {}: must be in [0, 1]", lane_margin));
}

std::string ToString(TrackState state) {
  switch (state) {
    case TrackState::kSearching: return "searching";
    case TrackState::kTracking: return "tracking";
    case TrackState::kCoasting: return "coasting";
    case TrackState::kLost: return "lost";
  }
  return "?";
}

void LaneTracker::Axis::Start(double measured, double noise, double rate_std) {
  value = measured;
  rate = 0;
  p00 = noise * noise;
  p01 = 0;
  p11 = rate_std * rate_std;
}

// x += dt v; P = F P F' + Q, with Q of a white-noise acceleration.
void LaneTracker::Axis::Predict(double dt, double acceleration) {
  value += dt * rate;
  const double q = acceleration * acceleration;
  p00 += 2 * dt * p01 + dt * dt * p11 + q * dt * dt * dt * dt / 4;
  p01 += dt * p11 + q * dt * dt * dt / 2;
  p11 += q * dt * dt;
}

double LaneTracker::Axis::InnovationSquared(double measured, double noise) const {
  const double y = measured - value;
  return y * y / (p00 + noise * noise);
}

void LaneTracker::Axis::Correct(double measured, double noise) {
  const double s = p00 + noise * noise;
  const double k0 = p00 / s, k1 = p01 / s;
  const double y = measured - value;
  value += k0 * y;
  rate += k1 * y;
  p11 -= k1 * p01;
  p01 *= 1 - k0;
  p00 *= 1 - k0;
}

LaneTracker::LaneTracker(LaneTrackerOptions options) : options_(options) { options_.Validate(); }

void LaneTracker::Reset() { *this = LaneTracker(options_); }

bool LaneTracker::Agrees(const Steering& a, const Steering& b) const {
  // The difference of two measurements has twice one's variance.
  const double d_offset = a.offset - b.offset, d_heading = a.heading_deg - b.heading_deg;
  const double r_offset = options_.offset_noise * options_.offset_noise;
  const double r_heading = options_.heading_noise_deg * options_.heading_noise_deg;
  return d_offset * d_offset / (2 * r_offset) + d_heading * d_heading / (2 * r_heading) <= options_.gate;
}

double LaneTrackerOptions::WidthToleranceOf(const std::string& width_kind) const {
  const auto own = kind_width_tolerance.find(width_kind);
  return own == kind_width_tolerance.end() ? width_tolerance : own->second;
}

bool LaneTracker::WidthAgrees(double tolerance, double track_width, double lane_width) {
  if (tolerance == 0 || track_width <= 0 || lane_width <= 0) return true;
  return std::abs(lane_width - track_width) <= tolerance * track_width;
}

bool LaneTracker::Confirms(const Steering& measurement, double lane_width, double width_tolerance) {
  if (candidate_ && Agrees(*candidate_, measurement) && WidthAgrees(width_tolerance, candidate_width_, lane_width)) {
    ++candidate_count_;
  } else {
    candidate_ = measurement;
    candidate_width_ = lane_width;
    candidate_count_ = 1;
  }
  return candidate_count_ >= options_.reacquire_frames;
}

void LaneTracker::AddWidth(Width& w, double lane_width) {
  if (lane_width <= 0) return;
  if (WidthKnown(w)) {
    // The width drifts only with the camera's pose: a slow average.
    w.width += kWidthSmoothing * (lane_width - w.width);
    return;
  }
  ++w.frames;
  w.width += (lane_width - w.width) / w.frames;
}

std::optional<double> LaneTracker::KnownWidth(const std::string& width_kind) const {
  const auto w = widths_.find(width_kind);
  if (w == widths_.end() || !WidthKnown(w->second) || w->second.width <= 0) return std::nullopt;
  return w->second.width;
}

std::optional<double> LaneTracker::InnovationSquared(double timestamp_s, const Steering& measurement) const {
  if (!tracking_) return std::nullopt;
  Axis offset = offset_, heading = heading_;
  const double dt = std::max(0.0, timestamp_s - last_time_);
  offset.Predict(dt, options_.offset_acceleration);
  heading.Predict(dt, options_.heading_acceleration_deg);
  return Innovation(offset, heading, measurement);
}

double LaneTracker::Innovation(const Axis& offset, const Axis& heading, const Steering& measurement) const {
  return offset.InnovationSquared(measurement.offset, options_.offset_noise) +
         heading.InnovationSquared(measurement.heading_deg, options_.heading_noise_deg);
}

std::string LaneTracker::AnotherLane(const Width& w, double lane_width) const {
  return fmt::format("another lane: {:.3f} wide, the track's {:.3f} (tolerance {:.0f}%)", lane_width, w.width,
                     100 * w.tolerance);
}

TrackedSteering LaneTracker::Output(TrackState state, std::string reason) const {
  TrackedSteering out;
  out.state = state;
  out.reason = std::move(reason);
  if (state != TrackState::kTracking && state != TrackState::kCoasting) return out;
  Steering s;
  s.offset = offset_.value;
  s.offset_px = offset_.value * pixels_per_offset_;
  s.heading_deg = heading_.value;
  out.steering = s;
  out.offset_std = std::sqrt(offset_.p00);
  out.heading_std_deg = std::sqrt(heading_.p00);
  out.confidence = std::min(1.0, options_.offset_noise / std::max(1e-12, out.offset_std));
  out.offset_rate = offset_.rate;
  out.heading_rate_deg = heading_.rate;
  return out;
}

TrackedSteering LaneTracker::Update(double timestamp_s, const std::optional<Steering>& measurement,
                                    double lane_width, const std::string& width_kind) {
  if (!std::isfinite(timestamp_s) || (started_ && timestamp_s <= last_time_))
    throw InputError(fmt::format("lane tracker: timestamp {} s is not after the previous frame's {} s", timestamp_s,
                                 last_time_));
  const double dt = started_ ? timestamp_s - last_time_ : 0;
  started_ = true;
  last_time_ = timestamp_s;
  if (measurement && measurement->offset != 0) pixels_per_offset_ = measurement->offset_px / measurement->offset;
  if (!measurement || !std::isfinite(lane_width)) lane_width = 0;
  const auto [kind, new_kind] = widths_.try_emplace(width_kind);
  Width& width = kind->second;
  if (new_kind) width.tolerance = options_.WidthToleranceOf(width_kind);

  // confirmed: reacquire_frames agreeing lanes (their width is known at
  // once); else one lane, whose width is known only if it is the track's.
  const auto start = [&](const Steering& m, bool confirmed) {
    // The rate that a second of the modelled acceleration builds up.
    offset_.Start(m.offset, options_.offset_noise, options_.offset_acceleration);
    heading_.Start(m.heading_deg, options_.heading_noise_deg, options_.heading_acceleration_deg);
    if (lane_width > 0) {
      if (confirmed) width.frames = options_.reacquire_frames;
      else if (!WidthKnown(width) || !WidthAgrees(width.tolerance, width.width, lane_width)) width.frames = 1;
      width.width = lane_width;
    }
    tracking_ = ever_tracked_ = true;
    last_accepted_ = timestamp_s;
    candidate_.reset();
    candidate_count_ = 0;
    return Output(TrackState::kTracking, "");
  };
  if (!tracking_) {
    if (!measurement)
      return Output(ever_tracked_ ? TrackState::kLost : TrackState::kSearching, "no lane in this frame");
    // The field's lanes keep their width through a loss: a lane as wide as
    // the last track's starts again at once, one of another width (another
    // field, or a camera moved) once reacquire_frames agree on it, but never
    // one about twice as wide or more: that spans a missed row, and a
    // stopped vehicle sees the same miss in every frame. A width not known
    // yet (a track of fewer frames) holds nothing back.
    if (TrackWidthAgrees(width, lane_width)) return start(*measurement, false);
    const bool missed_rows = lane_width >= (2 - width.tolerance) * width.width;
    if (!missed_rows && Confirms(*measurement, lane_width, width.tolerance)) return start(*measurement, true);
    return Output(TrackState::kLost, AnotherLane(width, lane_width) +
                                         (missed_rows ? ": a row missed, never a new track" : ", not yet confirmed"));
  }
  offset_.Predict(dt, options_.offset_acceleration);
  heading_.Predict(dt, options_.heading_acceleration_deg);
  std::string reason = "no lane in this frame";
  if (measurement && !TrackWidthAgrees(width, lane_width)) {
    // Not this field's lane: neither an update nor the start of a new track.
    reason = AnotherLane(width, lane_width);
  } else if (measurement) {
    const double nis = Innovation(offset_, heading_, *measurement);
    if (nis <= options_.gate) {
      offset_.Correct(measurement->offset, options_.offset_noise);
      heading_.Correct(measurement->heading_deg, options_.heading_noise_deg);
      AddWidth(width, lane_width);
      last_accepted_ = timestamp_s;
      candidate_.reset();
      candidate_count_ = 0;
      return Output(TrackState::kTracking, "");
    }
    // An outlier, or the first frames of a new lane: several that agree replace the track.
    if (Confirms(*measurement, lane_width, width.tolerance)) return start(*measurement, true);
    reason = fmt::format("outlier: offset {:.3f}, heading {:.1f} deg far from the track (innovation {:.1f} > gate {:.1f})",
                         measurement->offset, measurement->heading_deg, nis, options_.gate);
  }
  if (timestamp_s - last_accepted_ > options_.coast_s) {
    tracking_ = false;
    return Output(TrackState::kLost, fmt::format("{}; no usable lane for {:.2f} s (coast_s {:.2f})", reason,
                                                 timestamp_s - last_accepted_, options_.coast_s));
  }
  return Output(TrackState::kCoasting, reason);
}

}  // namespace agronav

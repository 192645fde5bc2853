// A run's DriveSteadiness (runner.hpp), frame by frame: a ring of the last
// frames' changes, so that a camera run of hours keeps no more.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "agronav/navigator.hpp"
#include "agronav/runner.hpp"

namespace agronav {

class SteadinessMeter {
 public:
  explicit SteadinessMeter(size_t frames);

  void Add(const NavState& state);
  DriveSteadiness Result() const;

 private:
  // The last `size` values added.
  class Ring {
   public:
    explicit Ring(size_t size) : size_(size) {}
    void Add(double value);
    ChangeStats Stats() const;

   private:
    size_t size_, next_ = 0;
    std::vector<double> values_;
  };

  // The change from the frame before, where both frames have the value.
  static void AddChange(std::optional<double>& last, std::optional<double> now, Ring& changes);

  size_t frames_;
  std::vector<DriveState> states_;  // a ring of the last frames' states
  size_t next_state_ = 0;
  std::optional<DriveState> last_state_;
  std::vector<bool> changed_;       // beside states_: the state differs from the frame's before
  std::optional<double> last_tracked_heading_, last_tracked_offset_, last_frame_heading_;
  Ring tracked_heading_, tracked_offset_, frame_heading_;
};

}  // namespace agronav

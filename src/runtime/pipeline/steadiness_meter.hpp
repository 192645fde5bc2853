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
  // The last `size` values added, in no particular order.
  template <typename T>
  class Ring {
   public:
    explicit Ring(size_t size) : size_(size) {}
    void Add(T value) {
      if (values_.size() < size_) {
        values_.push_back(value);
        return;
      }
      values_[next_] = value;
      next_ = (next_ + 1) % size_;
    }
    const std::vector<T>& values() const { return values_; }

   private:
    size_t size_, next_ = 0;
    std::vector<T> values_;
  };
  struct Frame {
    DriveState state;
    bool changed;  // the state differs from the frame's before
  };

  static ChangeStats Stats(const Ring<double>& changes);
  // The change from the frame before, where both frames have the value.
  static void AddChange(std::optional<double>& last, std::optional<double> now, Ring<double>& changes);

  Ring<Frame> frames_;
  std::optional<DriveState> last_state_;
  std::optional<double> last_tracked_heading_, last_tracked_offset_, last_frame_heading_;
  Ring<double> tracked_heading_, tracked_offset_, frame_heading_;
};

}  // namespace agronav

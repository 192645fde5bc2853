// The stage timings of a run's last frames, for its summary's medians: a
// ring of a fixed size, so that a camera run of hours keeps no more.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <vector>

#include "agronav/pipeline.hpp"

namespace agronav {

class RecentTimings {
 public:
  explicit RecentTimings(size_t frames) : frames_(frames) { assert(frames > 0); }

  void Add(const StageTiming& t) {
    if (timings_.size() < frames_) {
      timings_.push_back(t);
      return;
    }
    timings_[next_] = t;
    next_ = (next_ + 1) % frames_;
  }

  // Each stage's median over the kept frames (0 without any).
  StageTiming Medians() const {
    std::vector<double> seg, lines, total;
    for (const StageTiming& t : timings_) {
      seg.push_back(t.segmentation_ms);
      lines.push_back(t.lines_ms);
      total.push_back(t.total_ms);
    }
    return {Median(seg), Median(lines), Median(total)};
  }

 private:
  static double Median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  size_t frames_;
  std::vector<StageTiming> timings_;
  size_t next_ = 0;  // the oldest once the ring is full
};

}  // namespace agronav

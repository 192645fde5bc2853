// Internal: median wall times of repeated runs, after two warm-up runs each
// (allocator and oneDNN primitive caches).
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace agronav {

// Several cases timed in turn (A B A B ...): a slow phase of the machine
// weighs on every case alike, so their ratios hold even when the absolute
// times drift.
inline std::vector<double> InterleavedMedianMs(int repeats, const std::vector<std::function<void()>>& runs) {
  for (const auto& run : runs) {
    run();
    run();
  }
  std::vector<std::vector<double>> times(runs.size());
  for (int i = 0; i < repeats; ++i)
    for (size_t r = 0; r < runs.size(); ++r) {
      const auto start = std::chrono::steady_clock::now();
      runs[r]();
      times[r].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
  std::vector<double> medians;
  for (std::vector<double>& t : times) {
    std::sort(t.begin(), t.end());
    medians.push_back(t[t.size() / 2]);
  }
  return medians;
}

template <class F>
double MedianMs(int repeats, F&& run) {
  return InterleavedMedianMs(repeats, {std::function<void()>(std::forward<F>(run))}).front();
}

}  // namespace agronav

// Internal: the median wall time of a repeated run, after two warm-up runs
// (allocator and oneDNN primitive caches).
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace agronav {

template <class F>
double MedianMs(int repeats, F&& run) {
  run();
  run();
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

}  // namespace agronav

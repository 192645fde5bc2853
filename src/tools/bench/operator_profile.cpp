#include "agronav/tools/operator_profile.hpp"

#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <chrono>
#include <map>

namespace agronav {

std::vector<OperatorTime> ProfileOperators(int repeats, const std::function<void()>& run) {
  namespace profiler = torch::autograd::profiler;
  run();
  run();
  profiler::enableProfilerLegacy(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU));
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) run();
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const profiler::thread_event_lists lists = profiler::disableProfilerLegacy();

  // Pushes and pops nest per thread: an operator's self time is its span
  // less its children's spans.
  std::map<std::string, OperatorTime> by_name;
  double inside_ms = 0;
  for (const auto& events : lists) {
    struct Open {
      const profiler::LegacyEvent* push;
      double children_us;
    };
    std::vector<Open> stack;
    for (const profiler::LegacyEvent& e : events) {
      if (e.kindStr() == "push") {
        stack.push_back({&e, 0.0});
      } else if (e.kindStr() == "pop" && !stack.empty()) {
        const Open open = stack.back();
        stack.pop_back();
        const double span_us = open.push->cpuElapsedUs(e);
        OperatorTime& t = by_name[open.push->name()];
        t.name = open.push->name();
        t.self_ms += (span_us - open.children_us) / 1000.0;
        t.calls += 1;
        if (stack.empty()) inside_ms += span_us / 1000.0;
        else stack.back().children_us += span_us;
      }
    }
  }
  std::vector<OperatorTime> times;
  for (auto& [name, t] : by_name) times.push_back(t);
  times.push_back({"(outside operators)", std::max(0.0, wall_ms - inside_ms), 0});
  for (OperatorTime& t : times) {
    t.self_ms /= repeats;
    t.calls /= repeats;
  }
  std::sort(times.begin(), times.end(), [](const auto& a, const auto& b) { return a.self_ms > b.self_ms; });
  return times;
}

}  // namespace agronav

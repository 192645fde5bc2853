// Where inference time goes: libtorch's profiler over repeated runs, as each
// operator's self time (its time less that of the operators it calls) per run.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace agronav {

struct OperatorTime {
  std::string name;          // libtorch's operator name, or agronav::<kernel> for ours
  double self_ms = 0;        // per run
  double calls = 0;          // per run
};

// Runs `run` twice unprofiled (warm-up), then `repeats` times profiled.
// Sorted by self time, largest first; "(outside operators)" is the rest of
// the wall time.
std::vector<OperatorTime> ProfileOperators(int repeats, const std::function<void()>& run);

}  // namespace agronav

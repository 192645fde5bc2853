// configs/run.yaml and the ROS node's parameters: the pipeline's keys, the
// tracker, the camera calibration and the stops (ParseNavigatorOptions); the
// closed-loop simulation's configs/sim.yaml (LoadSimOptions).
#include "agronav/navigator.hpp"
#include "agronav/tools/simulation.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  if (size == 0) return 0;
  if (data[0] % 4 == 0) {
    const std::string path = fuzz::WriteScratch("sim.yaml", data + 1, size - 1);
    fuzz::ExpectOnlyAgronavErrors([&] { LoadSimOptions(path); });
  } else {
    fuzz::ExpectOnlyAgronavErrors([&] { ParseNavigatorOptions(fuzz::Text(data + 1, size - 1), "fuzz.yaml"); });
  }
  return 0;
}

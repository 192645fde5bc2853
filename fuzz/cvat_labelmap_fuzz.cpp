// A CVAT export's labelmap.txt (name:r,g,b:parts:actions lines).
#include "agronav/tools/datasets.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  const std::string path = fuzz::WriteScratch("labelmap.txt", data, size);
  fuzz::ExpectOnlyAgronavErrors([&] { ParseCvatLabelmap(path); });
  return 0;
}

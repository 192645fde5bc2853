// A video file through the run's input path (OpenFrameSource): open, then
// the first frames.
#include "agronav/frame_source.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  const std::string path = fuzz::WriteScratch("clip.avi", data, size);
  fuzz::ExpectOnlyAgronavErrors([&] {
    auto source = OpenFrameSource(path);
    FrameItem item;
    for (int i = 0; i < 4 && source->Next(item); ++i) {
    }
  });
  return 0;
}

// Image files as a run reads frames (ReadImage) and as data sets read label
// images (ReadLabelImage): any format OpenCV decodes, bounded in size.
#include "agronav/image_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  const std::string path = fuzz::WriteScratch("frame.img", data, size);
  ImageReadOptions options;
  options.max_pixels = 4 * 1000 * 1000;  // what a fuzzer may ask a decoder for
  fuzz::ExpectOnlyAgronavErrors([&] { ReadImage(path, options); });
  fuzz::ExpectOnlyAgronavErrors([&] { ReadLabelImage(path); });
  return 0;
}

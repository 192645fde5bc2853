// Line annotations: NKL and SEL text files, for an image of a size the
// input also picks.
#include "agronav/tools/datasets.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  if (size < 3) return 0;
  const ImageSize image{1 + data[1] * 8, 1 + data[2] * 8};
  const std::string path = fuzz::WriteScratch("lines.txt", data + 3, size - 3);
  if (data[0] % 2) fuzz::ExpectOnlyAgronavErrors([&] { ReadNklLines(path, image); });
  else fuzz::ExpectOnlyAgronavErrors([&] { ReadSelLines(path, image); });
  return 0;
}

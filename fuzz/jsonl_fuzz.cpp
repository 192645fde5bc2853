// The results.jsonl that agronav eval --predictions reads.
#include "agronav/results.hpp"
#include "agronav/tools/evaluation.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  const std::string path = fuzz::WriteScratch("results.jsonl", data, size);
  fuzz::ExpectOnlyAgronavErrors([&] { ReadResultRecords(path); });
  fuzz::ExpectOnlyAgronavErrors([&] { JsonlLinePredictor(path); });
  return 0;
}

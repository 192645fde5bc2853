// The training configs: agronav train fused | seg | lines --config F.
#include "agronav/tools/fused_training.hpp"
#include "agronav/tools/line_training.hpp"
#include "agronav/tools/seg_training.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  if (size == 0) return 0;
  const std::string path = fuzz::WriteScratch("train.yaml", data + 1, size - 1);
  switch (data[0] % 3) {
    case 0: fuzz::ExpectOnlyAgronavErrors([&] { LoadFusedTrainConfig(path); }); break;
    case 1: fuzz::ExpectOnlyAgronavErrors([&] { LoadSegTrainConfig(path); }); break;
    default: fuzz::ExpectOnlyAgronavErrors([&] { LoadLineTrainConfig(path); }); break;
  }
  return 0;
}

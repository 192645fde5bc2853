// Model files: the fused model, the segmentation model and the line model
// (.agronav archives read through libtorch).
#include "fuzz_support.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/lines/line_model_file.hpp"
#include "models/seg/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agronav;
  if (size == 0) return 0;
  const std::string path = fuzz::WriteScratch("model.agronav", data + 1, size - 1);
  switch (data[0] % 3) {
    case 0: fuzz::ExpectOnlyAgronavErrors([&] { LoadFusedModel(path); }); break;
    case 1: fuzz::ExpectOnlyAgronavErrors([&] { LoadSegModel(path); }); break;
    default: fuzz::ExpectOnlyAgronavErrors([&] { LoadLineModel(path); }); break;
  }
  return 0;
}

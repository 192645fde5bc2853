// Registers this library's models with agronav as the library is loaded
// (runtime/learned_models.hpp).
#include "models/learned_model_loaders.hpp"
#include "runtime/learned_models.hpp"

namespace agronav {
namespace {

[[maybe_unused]] const bool registered =
    RegisterLearnedModels({&LoadFusedNetworkModel, &LoadSegNetworkSegmenter, &LoadLineNetworkDetector});

}  // namespace
}  // namespace agronav

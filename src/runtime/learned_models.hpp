// The learned models' constructors live in agronav_models (libtorch, oneDNN);
// agronav holds only their interfaces, so that a program on the classical
// method never loads torch. agronav_models registers its constructors as it
// is loaded: by the dynamic linker where a program links it, else on the
// first Load of a learned model, which opens it beside libagronav.
#pragma once

#include <memory>
#include <string>

#include "agronav/fused_model.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/segmenter.hpp"

namespace agronav {

struct LearnedModelLoaders {
  std::unique_ptr<FusedModel> (*fused)(const std::string& path, const FusedModelOptions& options) = nullptr;
  std::unique_ptr<LearnedSegmenter> (*segmenter)(const std::string& path, const SegmenterOptions& options) = nullptr;
  std::unique_ptr<LearnedLineDetector> (*line_detector)(const std::string& path,
                                                        const LineDetectorOptions& options) = nullptr;
};

// agronav_models' one call, from a static initializer. Returns true.
bool RegisterLearnedModels(const LearnedModelLoaders& loaders);

// The registered loaders, loading agronav_models first where nothing has
// registered. Throws ConfigError naming the library and the loader's error
// where it cannot be loaded.
const LearnedModelLoaders& LearnedModels();

// Whether agronav_models is in the process (for the tests of the above).
bool LearnedModelsLoaded();

}  // namespace agronav

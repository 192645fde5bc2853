#include "runtime/learned_models.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr const char* kModelsLibrary = "libagronav_models.so.0";

std::mutex registry_mutex;
LearnedModelLoaders registered;  // guarded by registry_mutex
bool loaded = false;             // guarded by registry_mutex

// This library's folder: agronav_models is installed (and built) beside it.
std::filesystem::path ThisLibraryDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&ThisLibraryDirectory), &info) == 0 || !info.dli_fname) return {};
  return std::filesystem::path(info.dli_fname).parent_path();
}

// Opens agronav_models, whose static initializer registers its loaders. Kept
// open for the life of the process.
void OpenModelsLibrary() {
  const std::filesystem::path beside = ThisLibraryDirectory() / kModelsLibrary;
  std::string error;
  for (const std::string& name : {beside.string(), std::string(kModelsLibrary)}) {
    if (dlopen(name.c_str(), RTLD_LAZY | RTLD_GLOBAL)) return;
    const char* why = dlerror();
    error += std::string(error.empty() ? "" : "; ") + (why ? why : name + ": not loaded");
  }
  throw ConfigError(std::string("the learned models are in ") + kModelsLibrary + ", which could not be loaded (" +
                    error + "): install agronav whole, or run --method classical");
}

}  // namespace

bool RegisterLearnedModels(const LearnedModelLoaders& loaders) {
  const std::lock_guard<std::mutex> lock(registry_mutex);
  registered = loaders;
  loaded = true;
  return true;
}

bool LearnedModelsLoaded() {
  const std::lock_guard<std::mutex> lock(registry_mutex);
  return loaded;
}

const LearnedModelLoaders& LearnedModels() {
  if (!LearnedModelsLoaded()) OpenModelsLibrary();  // its initializer takes the lock itself
  const std::lock_guard<std::mutex> lock(registry_mutex);
  if (!loaded)
    throw ConfigError(std::string(kModelsLibrary) + " was loaded but registered no models (a foreign library?)");
  return registered;
}

FusedModel::~FusedModel() = default;
LearnedSegmenter::~LearnedSegmenter() = default;
LearnedLineDetector::~LearnedLineDetector() = default;

std::unique_ptr<FusedModel> FusedModel::Load(const std::string& path, const FusedModelOptions& options) {
  return LearnedModels().fused(path, options);
}

std::unique_ptr<LearnedSegmenter> LearnedSegmenter::Load(const std::string& path, const SegmenterOptions& options) {
  return LearnedModels().segmenter(path, options);
}

std::unique_ptr<LearnedLineDetector> LearnedLineDetector::Load(const std::string& path,
                                                               const LineDetectorOptions& options) {
  return LearnedModels().line_detector(path, options);
}

}  // namespace agronav

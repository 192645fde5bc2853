// The constructors behind FusedModel::Load, LearnedSegmenter::Load and
// LearnedLineDetector::Load (runtime/learned_models.hpp registers them).
#pragma once

#include <memory>
#include <string>

#include "agronav/fused_model.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/segmenter.hpp"

namespace agronav {

std::unique_ptr<FusedModel> LoadFusedNetworkModel(const std::string& path, const FusedModelOptions& options);
std::unique_ptr<LearnedSegmenter> LoadSegNetworkSegmenter(const std::string& path, const SegmenterOptions& options);
std::unique_ptr<LearnedLineDetector> LoadLineNetworkDetector(const std::string& path,
                                                             const LineDetectorOptions& options);

}  // namespace agronav

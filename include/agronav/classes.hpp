// Semantic classes, their colours, and the tables between class sets.
//
// Agroscapes (9): soil, crop, weed, sky, human, vehicle, building, fence, other.
// Adaptation (8):  soil, vegetation, sky, human, vehicle, building, fence, other
//                  (crop and weed merged, the domain-adaptation set).
// Masks hold class indices as 8-bit values; 255 means "ignore".
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace agronav {

inline constexpr std::uint8_t kIgnoreLabel = 255;

enum class ClassSet { kAgroscapes, kAdaptation };

namespace agroscapes {
enum : std::uint8_t { kSoil, kCrop, kWeed, kSky, kHuman, kVehicle, kBuilding, kFence, kOther, kCount };
}
namespace adaptation {
enum : std::uint8_t { kSoil, kVegetation, kSky, kHuman, kVehicle, kBuilding, kFence, kOther, kCount };
}

struct ClassInfo {
  std::string name;
  std::array<std::uint8_t, 3> rgb;
};

const std::vector<ClassInfo>& Classes(ClassSet set);
std::string ToString(ClassSet set);
// Parses "agroscapes" or "adaptation"; throws ConfigError otherwise.
ClassSet ParseClassSet(const std::string& name);

// A 256-entry lookup table from one label space to another (255 stays 255).
using LabelMap = std::array<std::uint8_t, 256>;

// Agroscapes -> adaptation: crop and weed become vegetation.
LabelMap AgroscapesToAdaptation();
// Adaptation -> Agroscapes: vegetation becomes crop (weeds cannot be told apart).
LabelMap AdaptationToAgroscapes();

enum class CityscapesIds { kLabelIds, kTrainIds };
// The paper's reorganization of Cityscapes into the adaptation set; classes
// the table does not name become ignore.
LabelMap CityscapesToAdaptation(CityscapesIds ids);

// Applies a LabelMap to an 8-bit single-channel mask.
cv::Mat RemapLabels(const cv::Mat& mask, const LabelMap& map);

// Colour image (BGR, CV_8UC3) of a class-index mask; ignore is black.
cv::Mat ColorizeMask(const cv::Mat& mask, ClassSet set);

}  // namespace agronav

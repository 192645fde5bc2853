#include "agronav/classes.hpp"

#include <cassert>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"

namespace agronav {

const std::vector<ClassInfo>& Classes(ClassSet set) {
  // Colours are the reference palette's (Cityscapes road, vegetation, sky,
  // person, car, building, wall, black) where it names the class; weed takes
  // Cityscapes' terrain green, which no other class uses.
  static const std::vector<ClassInfo> kAgroscapes = {
      {"soil", {128, 64, 128}},   {"crop", {107, 142, 35}},   {"weed", {152, 251, 152}},
      {"sky", {70, 130, 180}},    {"human", {220, 20, 60}},   {"vehicle", {0, 0, 142}},
      {"building", {70, 70, 70}}, {"fence", {102, 102, 156}}, {"other", {0, 0, 0}},
  };
  static const std::vector<ClassInfo> kAdaptation = {
      {"soil", {128, 64, 128}}, {"vegetation", {107, 142, 35}}, {"sky", {70, 130, 180}},
      {"human", {220, 20, 60}}, {"vehicle", {0, 0, 142}},       {"building", {70, 70, 70}},
      {"fence", {102, 102, 156}}, {"other", {0, 0, 0}},
  };
  return set == ClassSet::kAgroscapes ? kAgroscapes : kAdaptation;
}

std::string ToString(ClassSet set) { return set == ClassSet::kAgroscapes ? "agroscapes" : "adaptation"; }

ClassSet ParseClassSet(const std::string& name) {
  if (name == "agroscapes") return ClassSet::kAgroscapes;
  if (name == "adaptation") return ClassSet::kAdaptation;
  throw ConfigError("unknown class set '" + name + "' (expected agroscapes or adaptation)");
}

namespace {
LabelMap IgnoreAll() {
  LabelMap map;
  map.fill(kIgnoreLabel);
  return map;
}
}  // namespace

LabelMap AgroscapesToAdaptation() {
  namespace s = agroscapes;
  namespace a = adaptation;
  LabelMap map = IgnoreAll();
  map[s::kSoil] = a::kSoil;
  map[s::kCrop] = a::kVegetation;
  map[s::kWeed] = a::kVegetation;
  map[s::kSky] = a::kSky;
  map[s::kHuman] = a::kHuman;
  map[s::kVehicle] = a::kVehicle;
  map[s::kBuilding] = a::kBuilding;
  map[s::kFence] = a::kFence;
  map[s::kOther] = a::kOther;
  return map;
}

LabelMap AdaptationToAgroscapes() {
  namespace s = agroscapes;
  namespace a = adaptation;
  LabelMap map = IgnoreAll();
  map[a::kSoil] = s::kSoil;
  map[a::kVegetation] = s::kCrop;
  map[a::kSky] = s::kSky;
  map[a::kHuman] = s::kHuman;
  map[a::kVehicle] = s::kVehicle;
  map[a::kBuilding] = s::kBuilding;
  map[a::kFence] = s::kFence;
  map[a::kOther] = s::kOther;
  return map;
}

LabelMap CityscapesToAdaptation(CityscapesIds ids) {
  namespace a = adaptation;
  struct Row {
    int label_id;
    int train_id;
    std::uint8_t target;
  };
  // Cityscapes ids from its official labels table; the targets are the paper's.
  static const Row kTable[] = {
      {7, 0, a::kSoil},         // road
      {8, 1, a::kSoil},         // sidewalk
      {11, 2, a::kBuilding},    // building
      {12, 3, a::kFence},       // wall
      {13, 4, a::kFence},       // fence
      {17, 5, a::kOther},       // pole
      {19, 6, a::kOther},       // traffic light
      {20, 7, a::kOther},       // traffic sign
      {21, 8, a::kVegetation},  // vegetation
      {22, 9, a::kVegetation},  // terrain
      {23, 10, a::kSky},        // sky
      {24, 11, a::kHuman},      // person
      {25, 12, a::kHuman},      // rider
      {26, 13, a::kVehicle},    // car
      {27, 14, a::kVehicle},    // truck
      {28, 15, a::kVehicle},    // bus
      {31, 16, a::kVehicle},    // train
      {32, 17, a::kVehicle},    // motorcycle
      {33, 18, a::kVehicle},    // bicycle
  };
  LabelMap map = IgnoreAll();
  for (const Row& row : kTable) map[ids == CityscapesIds::kLabelIds ? row.label_id : row.train_id] = row.target;
  return map;
}

cv::Mat RemapLabels(const cv::Mat& mask, const LabelMap& map) {
  assert(mask.type() == CV_8UC1);
  cv::Mat out;
  cv::LUT(mask, cv::Mat(1, 256, CV_8UC1, const_cast<std::uint8_t*>(map.data())), out);
  return out;
}

cv::Mat ColorizeMask(const cv::Mat& mask, ClassSet set) {
  assert(mask.type() == CV_8UC1);
  cv::Mat lut(1, 256, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto& classes = Classes(set);
  for (size_t i = 0; i < classes.size(); ++i) {
    const auto& rgb = classes[i].rgb;
    lut.at<cv::Vec3b>(0, static_cast<int>(i)) = cv::Vec3b(rgb[2], rgb[1], rgb[0]);
  }
  cv::Mat bgr_mask, out;
  cv::cvtColor(mask, bgr_mask, cv::COLOR_GRAY2BGR);
  cv::LUT(bgr_mask, lut, out);
  return out;
}

}  // namespace agronav

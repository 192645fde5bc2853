#include "agronav/classes.hpp"

#include <set>

#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

TEST(Classes, BothSetsHaveDistinctNamesAndColours) {
  for (ClassSet set : {ClassSet::kAgroscapes, ClassSet::kAdaptation}) {
    const auto& classes = Classes(set);
    std::set<std::string> names;
    std::set<std::array<std::uint8_t, 3>> colours;
    for (const ClassInfo& c : classes) {
      names.insert(c.name);
      colours.insert(c.rgb);
    }
    EXPECT_EQ(names.size(), classes.size());
    EXPECT_EQ(colours.size(), classes.size());
  }
  EXPECT_EQ(Classes(ClassSet::kAgroscapes).size(), 9u);
  EXPECT_EQ(Classes(ClassSet::kAdaptation).size(), 8u);
  EXPECT_EQ(Classes(ClassSet::kAdaptation)[adaptation::kVegetation].name, "vegetation");
  EXPECT_EQ(Classes(ClassSet::kAgroscapes)[agroscapes::kWeed].name, "weed");
}

TEST(Classes, ReferencePaletteWhereItNamesTheClass) {
  using Rgb = std::array<std::uint8_t, 3>;
  const auto& a = Classes(ClassSet::kAdaptation);
  EXPECT_EQ(a[adaptation::kSoil].rgb, (Rgb{128, 64, 128}));
  EXPECT_EQ(a[adaptation::kVegetation].rgb, (Rgb{107, 142, 35}));
  EXPECT_EQ(a[adaptation::kSky].rgb, (Rgb{70, 130, 180}));
  EXPECT_EQ(a[adaptation::kHuman].rgb, (Rgb{220, 20, 60}));
  EXPECT_EQ(a[adaptation::kVehicle].rgb, (Rgb{0, 0, 142}));
  EXPECT_EQ(a[adaptation::kBuilding].rgb, (Rgb{70, 70, 70}));
  EXPECT_EQ(a[adaptation::kOther].rgb, (Rgb{0, 0, 0}));
}

TEST(Classes, AgroscapesToAdaptationMergesCropAndWeed) {
  const LabelMap map = AgroscapesToAdaptation();
  EXPECT_EQ(map[agroscapes::kCrop], adaptation::kVegetation);
  EXPECT_EQ(map[agroscapes::kWeed], adaptation::kVegetation);
  EXPECT_EQ(map[agroscapes::kSky], adaptation::kSky);
  EXPECT_EQ(map[agroscapes::kOther], adaptation::kOther);
  EXPECT_EQ(map[9], kIgnoreLabel);  // not a class
  EXPECT_EQ(map[kIgnoreLabel], kIgnoreLabel);
  // Every adaptation class comes back unchanged through the inverse table.
  const LabelMap back = AdaptationToAgroscapes();
  for (int c = 0; c < adaptation::kCount; ++c) EXPECT_EQ(map[back[c]], c);
}

TEST(Classes, CityscapesTableFollowsThePaper) {
  const LabelMap ids = CityscapesToAdaptation(CityscapesIds::kLabelIds);
  const LabelMap train = CityscapesToAdaptation(CityscapesIds::kTrainIds);
  struct Case { int label_id, train_id, expected; };
  const Case cases[] = {
      {7, 0, adaptation::kSoil},     {8, 1, adaptation::kSoil},      {21, 8, adaptation::kVegetation},
      {22, 9, adaptation::kVegetation}, {23, 10, adaptation::kSky},  {24, 11, adaptation::kHuman},
      {25, 12, adaptation::kHuman},  {11, 2, adaptation::kBuilding}, {12, 3, adaptation::kFence},
      {13, 4, adaptation::kFence},   {26, 13, adaptation::kVehicle}, {33, 18, adaptation::kVehicle},
      {17, 5, adaptation::kOther},   {20, 7, adaptation::kOther},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(ids[c.label_id], c.expected) << "labelId " << c.label_id;
    EXPECT_EQ(train[c.train_id], c.expected) << "trainId " << c.train_id;
  }
  // Unmapped: unlabeled 0, ground 6, parking 9, caravan 29, trailer 30, license plate (-1 as 255).
  for (int unmapped : {0, 6, 9, 29, 30, 255}) EXPECT_EQ(ids[unmapped], kIgnoreLabel) << unmapped;
  EXPECT_EQ(train[255], kIgnoreLabel);
  EXPECT_EQ(train[19], kIgnoreLabel);
}

TEST(Classes, RemapAndColorize) {
  cv::Mat mask = (cv::Mat_<std::uint8_t>(1, 4) << agroscapes::kCrop, agroscapes::kWeed, agroscapes::kSky, 255);
  const cv::Mat remapped = RemapLabels(mask, AgroscapesToAdaptation());
  EXPECT_EQ(remapped.at<std::uint8_t>(0, 0), adaptation::kVegetation);
  EXPECT_EQ(remapped.at<std::uint8_t>(0, 1), adaptation::kVegetation);
  EXPECT_EQ(remapped.at<std::uint8_t>(0, 2), adaptation::kSky);
  EXPECT_EQ(remapped.at<std::uint8_t>(0, 3), 255);

  const cv::Mat colour = ColorizeMask(remapped, ClassSet::kAdaptation);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 0), cv::Vec3b(35, 142, 107));  // BGR of (107, 142, 35)
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 2), cv::Vec3b(180, 130, 70));
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 0));
}

TEST(Classes, ParseClassSet) {
  EXPECT_EQ(ParseClassSet("agroscapes"), ClassSet::kAgroscapes);
  EXPECT_EQ(ParseClassSet(ToString(ClassSet::kAdaptation)), ClassSet::kAdaptation);
  EXPECT_THROW(ParseClassSet("cityscapes"), ConfigError);
}

}  // namespace
}  // namespace agronav

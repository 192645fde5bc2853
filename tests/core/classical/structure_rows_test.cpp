#include "agronav/structure_rows.hpp"

#include <cmath>

#include <gmock/gmock.h>
#include <opencv2/imgproc.hpp>
#include <gtest/gtest.h>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

constexpr int kWidth = 320, kHeight = 240;
constexpr double kHorizon = 60, kVanishingX = 140, kSpacing = 48, kFirstCrest = 30;
const Line kLevelHorizon{{0, kHorizon}, {kWidth - 1.0, kHorizon}};

// Ridges by hand: the ground's brightness is a cosine of where the ray from
// the vanishing point through the pixel meets the bottom row, brightest on
// the crests at x_b = 30 + 48 k; the sky above is flat; noise from a fixed seed.
cv::Mat Ridges(double amplitude, double noise) {
  cv::Mat grey(kHeight, kWidth, CV_64F);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      if (y <= kHorizon) {
        grey.at<double>(y, x) = 200;
        continue;
      }
      const double x_b = kVanishingX + (x - kVanishingX) * (kHeight - 1 - kHorizon) / (y - kHorizon);
      grey.at<double>(y, x) = 110 + amplitude * std::cos(2 * M_PI * (x_b - kFirstCrest) / kSpacing);
    }
  cv::Mat n(kHeight, kWidth, CV_64F);
  cv::RNG(7).fill(n, cv::RNG::NORMAL, 0, noise);
  grey += n;
  cv::Mat bytes, bgr;
  grey.convertTo(bytes, CV_8U);
  cv::cvtColor(bytes, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

TEST(DetectStructureRows, FindsTheCrestsThroughTheVanishingPoint) {
  const std::vector<ScoredLine> rows = DetectStructureRows(Ridges(30, 6), kLevelHorizon, {});
  ASSERT_GE(rows.size(), 4u);  // min_rows; 5 are found here (of 7 crests at the bottom)
  int on_crest = 0;
  for (const ScoredLine& r : rows) {
    const double x_b = *XAtRow(r.line, kHeight - 1);
    const double k = std::round((x_b - kFirstCrest) / kSpacing);
    on_crest += std::abs(x_b - (kFirstCrest + k * kSpacing)) <= 4;
  }
  // The crests in view (bottom x 30, 78, ..., 318 and the side ones beyond) are the rows.
  EXPECT_GE(on_crest, static_cast<int>(rows.size()) - 1);
  // Every pair meets at the vanishing point.
  const auto vp = Intersection(rows[0].line, rows[1].line);
  ASSERT_TRUE(vp);
  EXPECT_NEAR(vp->x, kVanishingX, 3);
  EXPECT_NEAR(vp->y, kHorizon, 1e-6);  // on the horizon by construction
}

TEST(DetectStructureRows, ATiltedHorizonCarriesTheVanishingPoint) {
  // Rolled by the horizon only (the pattern stays): the point is found on it.
  const Line tilted{{0, kHorizon - 0.05 * kVanishingX}, {kWidth - 1.0, kHorizon + 0.05 * (kWidth - 1 - kVanishingX)}};
  const std::vector<ScoredLine> rows = DetectStructureRows(Ridges(30, 6), tilted, {});
  ASSERT_GE(rows.size(), 4u);
  const auto vp = Intersection(rows[0].line, rows[1].line);
  ASSERT_TRUE(vp);
  EXPECT_NEAR(vp->x, kVanishingX, 6);
}

TEST(DetectStructureRows, FlatGroundAndNoHorizonRoomGiveNoRows) {
  // Soil without rows: grain only.
  EXPECT_TRUE(DetectStructureRows(Ridges(0, 8), kLevelHorizon, {}).empty());
  // The horizon at the bottom: no ground to read.
  const Line low{{0, kHeight - 3.0}, {kWidth - 1.0, kHeight - 3.0}};
  EXPECT_TRUE(DetectStructureRows(Ridges(30, 6), low, {}).empty());
}

TEST(StructureMask, MarksTheCrestsBelowTheHorizonOnly) {
  const cv::Mat mask = StructureMask(Ridges(30, 0), kLevelHorizon, {});
  EXPECT_EQ(cv::countNonZero(mask.rowRange(0, kHorizon + 1)), 0);
  // On the bottom row the crests at x = 30, 78, ... are marked, the furrows between not.
  for (double crest = kFirstCrest; crest < kWidth; crest += kSpacing) {
    EXPECT_EQ(mask.at<std::uint8_t>(kHeight - 1, static_cast<int>(crest)), 255) << crest;
    const int furrow = static_cast<int>(crest + kSpacing / 2);
    if (furrow < kWidth) {
      EXPECT_EQ(mask.at<std::uint8_t>(kHeight - 1, furrow), 0) << furrow;
    }
  }
  EXPECT_THROW(StructureMask(cv::Mat(), kLevelHorizon, {}), InputError);
}

TEST(VegetationShareBelow, CountsTheGroundOnlyByHand) {
  cv::Mat labels(10, 10, CV_8UC1, cv::Scalar(adaptation::kSky));
  labels.rowRange(5, 10).setTo(adaptation::kSoil);           // ground: rows 5-9, 50 pixels
  labels(cv::Rect(0, 5, 2, 5)).setTo(adaptation::kVegetation);  // 10 of them green
  labels(cv::Rect(0, 0, 10, 2)).setTo(adaptation::kVegetation);  // trees above the horizon: not counted
  EXPECT_DOUBLE_EQ(VegetationShareBelow(labels, Line{{0, 4.5}, {9, 4.5}}), 0.2);
  EXPECT_DOUBLE_EQ(VegetationShareBelow(labels, Line{{0, 20}, {9, 20}}), 0.0);  // no ground in view
}

TEST(StructureRowOptions, ValidateNamesTheField) {
  StructureRowOptions o;
  o.row_contrast = 1.5;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("structure_rows.row_contrast = 1.5"));
  }
  o = {};
  o.min_rows = 20;  // above max_rows
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.window_fraction = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.max_vegetation_share_first = 0.2;  // above max_vegetation_share
  EXPECT_THROW(o.Validate(), ConfigError);
  EXPECT_NO_THROW(StructureRowOptions{}.Validate());
}

}  // namespace
}  // namespace agronav

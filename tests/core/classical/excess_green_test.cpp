#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/classical.hpp"
#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

double Share(const cv::Mat& labels, int cls) { return cv::countNonZero(labels == cls) / double(labels.total()); }

TEST(ExcessGreen, SeparatesPlantsFromSoilExactlyOnAHandMadeFrame) {
  cv::Mat frame(60, 80, CV_8UC3, cv::Scalar(70, 100, 130));       // brown soil (BGR)
  cv::rectangle(frame, cv::Rect(10, 20, 15, 30), cv::Scalar(40, 160, 60), cv::FILLED);  // leaves
  cv::rectangle(frame, cv::Rect(50, 25, 20, 20), cv::Scalar(30, 140, 50), cv::FILLED);
  ExcessGreenOptions options;
  options.detect_sky = false;
  const cv::Mat labels = SegmentExcessGreen(frame, options);
  cv::Mat expected(60, 80, CV_8UC1, cv::Scalar(adaptation::kSoil));
  expected(cv::Rect(10, 20, 15, 30)).setTo(adaptation::kVegetation);
  expected(cv::Rect(50, 25, 20, 20)).setTo(adaptation::kVegetation);
  EXPECT_EQ(cv::countNonZero(labels != expected), 0);
}

TEST(ExcessGreen, BareSoilIsNotSplitInTwo) {
  // Brown soil under uneven light: brightness varies, the hue does not
  // (ExG = 2 * 95 - 120 - 75 < 0 everywhere).
  cv::Mat light(60, 80, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(light, cv::RNG::UNIFORM, 0, 80);
  cv::Mat frame(60, 80, CV_8UC3, cv::Scalar(75, 95, 120));
  cv::Mat light3;
  cv::cvtColor(light, light3, cv::COLOR_GRAY2BGR);
  frame += light3;
  EXPECT_EQ(Share(SegmentExcessGreen(frame, {}), adaptation::kVegetation), 0.0);
}

TEST(ExcessGreen, FindsSkyAboveTheFieldButNotBrightSoil) {
  cv::Mat frame(90, 120, CV_8UC3, cv::Scalar(70, 100, 130));
  frame.rowRange(0, 30).setTo(cv::Scalar(200, 150, 90));  // clear blue sky (BGR)
  const cv::Mat labels = SegmentExcessGreen(frame, {});
  EXPECT_EQ(cv::countNonZero(labels.rowRange(0, 30) != adaptation::kSky), 0);
  EXPECT_EQ(cv::countNonZero(labels.rowRange(30, 90) == adaptation::kSky), 0);

  // Sunlit grey soil at the top of a downward view is textured: not sky.
  cv::Mat soil(90, 120, CV_8UC3);
  cv::RNG rng(9);
  rng.fill(soil, cv::RNG::UNIFORM, cv::Scalar(150, 150, 150), cv::Scalar(255, 255, 255));
  EXPECT_LT(Share(SegmentExcessGreen(soil, {}), adaptation::kSky), 0.01);
}

TEST(ExcessGreen, AgreesWithThePerspectiveVegetationMasks) {
  // Two real row-crop images with binary vegetation masks (shared/data); the
  // IoU over both together (measured 0.55; docs/results.md) must hold.
  double intersection = 0, union_ = 0;
  for (const char* stem : {"crop_row_538", "crop_row_550"}) {
    const cv::Mat frame = ReadImage(test::SharedData(std::string("perspective-veg/") + stem + ".JPG"));
    const cv::Mat truth = ReadImage(test::SharedData(std::string("perspective-veg/") + stem + ".png"));
    cv::Mat truth_veg;
    cv::extractChannel(truth, truth_veg, 0);
    truth_veg = truth_veg > 128;
    const cv::Mat veg = SegmentExcessGreen(frame, {}) == adaptation::kVegetation;
    intersection += cv::countNonZero(veg & truth_veg);
    union_ += cv::countNonZero(veg | truth_veg);
  }
  EXPECT_GT(intersection / union_, 0.5);
}

TEST(ExcessGreenOptions, ValidateNamesTheField) {
  ExcessGreenOptions options;
  options.min_exg = 300;
  EXPECT_THROW(options.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav

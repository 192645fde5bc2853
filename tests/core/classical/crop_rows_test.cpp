#include <gtest/gtest.h>

#include "agronav/classes.hpp"
#include "agronav/classical.hpp"
#include "agronav/error.hpp"
#include "agronav/lane.hpp"

namespace agronav {
namespace {

TEST(DetectCropRows, EmptyOrUniformMasksHaveNoRows) {
  EXPECT_TRUE(DetectCropRows(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), {}).empty());
  EXPECT_TRUE(DetectCropRows(cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)), {}).empty());
  EXPECT_TRUE(DetectCropRows(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), {}).empty());
}

TEST(DetectCropRows, ParallelRowsOfATopDownView) {
  cv::Mat mask(240, 320, CV_8UC1, cv::Scalar(0));
  for (int x : {40, 120, 200, 280}) mask.colRange(x - 8, x + 8).setTo(255);
  const std::vector<ScoredLine> rows = DetectCropRows(mask, {});
  ASSERT_EQ(rows.size(), 4u);
  for (const ScoredLine& r : rows) EXPECT_NEAR(r.line.p1.x, r.line.p2.x, 3.0);
}

TEST(RowDetectorOptions, ValidateNamesTheField) {
  RowDetectorOptions options;
  options.max_rows = 0;
  EXPECT_THROW(options.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav

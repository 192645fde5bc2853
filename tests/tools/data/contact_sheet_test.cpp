#include "agronav/tools/contact_sheet.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

TEST(ContactSheet, TilesRowByRowAtTheTileWidth) {
  std::vector<cv::Mat> pictures;
  for (int i = 0; i < 5; ++i) pictures.emplace_back(50, 100, CV_8UC3, cv::Scalar(40 * i, 0, 0));
  const cv::Mat sheet = ContactSheet(pictures, {"a", "b"}, 2, 60);
  // 3 rows of 30 px tiles (100x50 scaled to 60 wide), 4 px gaps.
  EXPECT_EQ(sheet.cols, 2 * 60 + 4);
  EXPECT_EQ(sheet.rows, 3 * 30 + 2 * 4);
  // The fifth tile sits in the third row, first column.
  EXPECT_EQ(sheet.at<cv::Vec3b>(2 * 34 + 25, 30)[0], 160);
  EXPECT_EQ(ContactSheet({}, {}, 3, 10).total(), 1u);
}

}  // namespace
}  // namespace agronav

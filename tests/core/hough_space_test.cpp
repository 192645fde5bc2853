#include "agronav/hough_space.hpp"

#include <gtest/gtest.h>

namespace agronav {
namespace {

const HoughGrid kGrid{{400, 400}, 100, 100};

TEST(HoughLabelMap, IsolatedLineGivesTheBinomialPeak) {
  // algorithms.md 3.5: peak 1, axis neighbours 4*6/36 and 1*6/36, diagonal 16/36.
  const cv::Mat map = HoughLabelMap({Line{{300, 0}, {300, 399}}}, kGrid);  // vertical x = 300: bin (0, 67)
  const cv::Mat inner = HoughLabelMap({Line{{0, 100}, {399, 100}}}, kGrid);  // horizontal y = 100: bin (50, 33)
  ASSERT_EQ(inner.type(), CV_32F);
  ASSERT_EQ(inner.rows, 100);
  EXPECT_FLOAT_EQ(inner.at<float>(50, 33), 1.0f);
  EXPECT_NEAR(inner.at<float>(51, 33), 24.0 / 36, 1e-6);
  EXPECT_NEAR(inner.at<float>(50, 35), 6.0 / 36, 1e-6);
  EXPECT_NEAR(inner.at<float>(49, 32), 16.0 / 36, 1e-6);
  EXPECT_NEAR(inner.at<float>(52, 35), 1.0 / 36, 1e-6);
  EXPECT_FLOAT_EQ(inner.at<float>(50, 36), 0.0f);
  // At theta 0 the map is cut by its border (reflect-101 mirrors only the
  // empty rows 1, 2), so the rows inside keep their binomial weights.
  double max = 0;
  cv::Point where;
  cv::minMaxLoc(map, nullptr, &max, nullptr, &where);
  EXPECT_FLOAT_EQ(static_cast<float>(max), 1.0f);
  EXPECT_EQ(where, cv::Point(67, 0));
  EXPECT_NEAR(map.at<float>(1, 67), 24.0 / 36, 1e-6);
}

TEST(HoughLabelMap, TwoLinesAndNoLine) {
  const cv::Mat two = HoughLabelMap({Line{{0, 100}, {399, 100}}, Line{{0, 0}, {399, 399}}}, kGrid);
  EXPECT_FLOAT_EQ(two.at<float>(50, 33), 1.0f);
  EXPECT_FLOAT_EQ(two.at<float>(75, 50), 1.0f);
  EXPECT_EQ(cv::countNonZero(HoughLabelMap({}, kGrid)), 0);
}

TEST(LinesToGridImage, ClampsScalesAndRoundsHalfToEven) {
  // 800x600 image -> 400x400: x / 2, y * 2 / 3; x = 1001 clamps to 799.
  const std::vector<Line> out = LinesToGridImage({Line{{5, 3}, {1001, 599}}}, {800, 600}, kGrid);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].p1.x, 2);    // 2.5 -> 2 (half to even)
  EXPECT_EQ(out[0].p1.y, 2);    // 2.0
  EXPECT_EQ(out[0].p2.x, 400);  // 799 * 0.5 = 399.5 -> 400 (even), as the reference
  EXPECT_EQ(out[0].p2.y, 399);  // 599 * 2/3 = 399.33
  EXPECT_TRUE(LinesToGridImage({Line{{10, 10}, {10.4, 10.4}}}, {400, 400}, kGrid).empty());
}

TEST(FlipHorizontally, MirrorsXAndTheBin) {
  const Line line{{100, 0}, {250, 399}};
  const Line flipped = FlipHorizontally(line, 400);
  EXPECT_EQ(flipped.p1.x, 299);
  EXPECT_EQ(flipped.p2.x, 149);
  EXPECT_EQ(flipped.p1.y, 0);
  // A mirrored line has the mirrored normal angle (theta -> numangle - theta)
  // and the same distance: x cos(pi - t) = -x cos t, and x itself changes sign.
  const HoughBin a = LineToBin(line, kGrid), b = LineToBin(flipped, kGrid);
  EXPECT_EQ(a.theta + b.theta, 100);
  EXPECT_NEAR(a.rho, b.rho, 1);
  const Line twice = FlipHorizontally(flipped, 400);
  EXPECT_EQ(twice.p1.x, line.p1.x);
  EXPECT_EQ(twice.p2.x, line.p2.x);
}

TEST(HoughPeaks, FourConnectedComponentsWithUnweightedCentroids) {
  cv::Mat p = cv::Mat::zeros(10, 10, CV_32F);
  p.at<float>(1, 1) = 0.9f;  // component A: (1,1), (1,2), (2,1)
  p.at<float>(1, 2) = 0.2f;
  p.at<float>(2, 1) = 0.3f;
  p.at<float>(3, 2) = 0.5f;  // diagonal to (2,1): a separate component under 4-connectivity
  p.at<float>(0, 8) = 0.4f;  // first pixel earlier in raster order than A's
  p.at<float>(5, 5) = 0.1f;  // not above the threshold (strict)
  const std::vector<HoughPeak> peaks = HoughPeaks(p, 0.1);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_DOUBLE_EQ(peaks[0].theta, 0);
  EXPECT_DOUBLE_EQ(peaks[0].rho, 8);
  EXPECT_DOUBLE_EQ(peaks[1].theta, 4.0 / 3);
  EXPECT_DOUBLE_EQ(peaks[1].rho, 4.0 / 3);
  EXPECT_EQ(peaks[1].pixels, 3);
  EXPECT_NEAR(peaks[1].score, 0.9, 1e-6);
  EXPECT_DOUBLE_EQ(peaks[2].theta, 3);
  EXPECT_DOUBLE_EQ(peaks[2].rho, 2);
}

TEST(LinesFromHoughMap, DecodesTheLabelOfALineBackToIt) {
  // Target of a line, used as a probability map: the single component
  // decodes to the reference's reverse mapping of its bin.
  const Line diagonal{{0, 0}, {399, 399}};
  const std::vector<ScoredLine> lines = LinesFromHoughMap(HoughLabelMap({diagonal}, kGrid), kGrid, {0.5, 0}, {400, 400});
  ASSERT_EQ(lines.size(), 1u);
  // (75, 50) -> (y1, x1, y2, x2) = (0, 0, 398, 399), algorithms.md 1.6.
  EXPECT_EQ(lines[0].line.p1.y, 0);
  EXPECT_EQ(lines[0].line.p1.x, 0);
  EXPECT_EQ(lines[0].line.p2.y, 398);
  EXPECT_EQ(lines[0].line.p2.x, 399);
  EXPECT_FLOAT_EQ(static_cast<float>(lines[0].score), 1.0f);
  // At another output size the ends are re-extended there (section 1.7).
  const auto big = LinesFromHoughMap(HoughLabelMap({diagonal}, kGrid), kGrid, {0.5, 0}, {800, 400});
  ASSERT_EQ(big.size(), 1u);
  EXPECT_NEAR(big[0].line.p2.x, 798, 2);
}

TEST(LinesFromHoughMap, EmptyMapIsAValidEmptyResultAndTheCapKeepsTheBest) {
  EXPECT_TRUE(LinesFromHoughMap(cv::Mat::zeros(100, 100, CV_32F), kGrid, {}, {640, 360}).empty());
  cv::Mat p = cv::Mat::zeros(100, 100, CV_32F);
  p.at<float>(10, 40) = 0.3f;
  p.at<float>(50, 60) = 0.9f;
  p.at<float>(80, 45) = 0.6f;
  const auto all = LinesFromHoughMap(p, kGrid, {0.1, 0}, {400, 400});
  EXPECT_EQ(all.size(), 3u);
  const auto best = LinesFromHoughMap(p, kGrid, {0.1, 2}, {400, 400});
  ASSERT_EQ(best.size(), 2u);
  EXPECT_NEAR(best[0].score, 0.9, 1e-6);
  EXPECT_NEAR(best[1].score, 0.6, 1e-6);
}

}  // namespace
}  // namespace agronav

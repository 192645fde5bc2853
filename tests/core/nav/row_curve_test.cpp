#include "agronav/row_curve.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr int kW = 640, kH = 360;

// A row of vegetation 9 px wide along x = curve(y), from row `top` down.
template <class F>
cv::Mat DrawRow(F&& curve, int top, cv::Mat mask = cv::Mat::zeros(kH, kW, CV_8UC1)) {
  for (int y = top; y < kH; ++y) {
    const int x = static_cast<int>(std::lround(curve(y)));
    cv::line(mask, {x - 4, y}, {x + 4, y}, cv::Scalar(255));
  }
  return mask;
}

TEST(RowCurve, RecoversABendingRowFromItsChord) {
  auto row = [](double y) { return 260 + 0.25 * (kH - 1 - y) + 0.0015 * (kH - 1 - y) * (kH - 1 - y); };
  const cv::Mat mask = DrawRow(row, 120);
  const Line chord = *ClipToImage({{row(120), 120}, {row(kH - 1), kH - 1.0}}, {kW, kH});
  const std::optional<RowCurve> curve = FitRowCurve(chord, mask, {});
  ASSERT_TRUE(curve.has_value());
  for (double y = 130; y < kH; y += 10) EXPECT_NEAR(curve->XAt(y), row(y), 1.0) << "row " << y;
  EXPECT_GT(curve->c, 0.001);  // it bends
  EXPECT_NEAR(curve->bottom, kH - 1, 1e-9);
  EXPECT_LE(curve->top, 125);
  ASSERT_GE(curve->points.size(), 2u);
  EXPECT_NEAR(curve->points.back().y, kH - 1, 1e-9);
  for (size_t i = 1; i < curve->points.size(); ++i) EXPECT_GT(curve->points[i].y, curve->points[i - 1].y);
}

TEST(RowCurve, AStraightRowStaysStraight) {
  auto row = [](double y) { return 100 + 0.5 * y; };
  const cv::Mat mask = DrawRow(row, 0);
  const std::optional<RowCurve> curve = FitRowCurve({{100, 0}, {row(kH - 1), kH - 1.0}}, mask, {});
  ASSERT_TRUE(curve.has_value());
  EXPECT_NEAR(curve->c, 0, 1e-5);
  EXPECT_NEAR(curve->b, 0.5, 0.01);
}

TEST(RowCurve, NoRowPixelsOrScatterGiveNoCurve) {
  const Line line{{300, 0}, {320, kH - 1.0}};
  EXPECT_FALSE(FitRowCurve(line, cv::Mat::zeros(kH, kW, CV_8UC1), {}).has_value());
  cv::Mat noise(kH, kW, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 2);
  noise = noise > 0;
  // Scattered vegetation fills the band evenly: its centroids line up, but
  // the pixels spread over the whole band (0.58 of its half width).
  EXPECT_FALSE(FitRowCurve(line, noise, {}).has_value());
  RowCurveOptions lax;
  lax.max_spread_fraction = 1.0;
  EXPECT_TRUE(FitRowCurve(line, noise, lax).has_value());  // the spread is what refuses it
  RowCurveOptions off;
  off.enabled = false;
  EXPECT_FALSE(FitRowCurve(line, DrawRow([](double) { return 310.0; }, 0), off).has_value());
}

// Two curves symmetric about x = 330: the centerline is x = 330 on every row,
// so the offset is 330 - 320 = 10 px and the heading 0.
TEST(RowCurve, TheCentreFollowsTwoCurves) {
  RowCurve left, right;
  left.a = 330 - 100;
  left.c = -0.001;
  right.a = 330 + 100;
  right.c = 0.001;
  left.top = right.top = 100;
  left.bottom = right.bottom = kH - 1;
  LaneEstimate estimate;
  estimate.status = LaneStatus::kOk;
  ASSERT_TRUE(FollowCurves(left, right, {kW, kH}, {}, estimate));
  ASSERT_TRUE(estimate.steering.has_value());
  EXPECT_NEAR(estimate.steering->offset_px, 10, 1e-9);
  EXPECT_NEAR(estimate.steering->heading_deg, 0, 1e-9);
  EXPECT_EQ(estimate.centerline.front().y, 240);  // ceil(2H/3)
  EXPECT_EQ(estimate.centerline.back().y, kH - 1);
  // A curve that stops above the bottom third leaves the straight estimate.
  left.bottom = 200;
  LaneEstimate untouched;
  EXPECT_FALSE(FollowCurves(left, right, {kW, kH}, {}, untouched));
  EXPECT_TRUE(untouched.centerline.empty());
}

TEST(RowCurve, BadOptionsNameTheField) {
  RowCurveOptions o;
  o.band_fraction = 0.5;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.min_rows = 2;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.max_spread_fraction = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
  o = {};
  o.step_px = 0;
  EXPECT_THROW(o.Validate(), ConfigError);
}

}  // namespace
}  // namespace agronav

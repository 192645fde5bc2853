#include "agronav/tools/metrics.hpp"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using nlohmann::json;

json Cases() {
  std::ifstream in(test::TestData("metrics_cases.json"));
  EXPECT_TRUE(in) << "missing tests/data/metrics_cases.json";
  return json::parse(in);
}

Line LineOf(const json& v) { return Line{{v[0], v[1]}, {v[2], v[3]}}; }

TEST(EaScore, HandComputedCases) {
  const ImageSize frame{400, 400};
  const Line horizontal{{0, 100}, {399, 100}};
  EXPECT_DOUBLE_EQ(EaScore(horizontal, horizontal, frame), 1.0);
  // Same midpoint, perpendicular: S_theta = 0.
  EXPECT_DOUBLE_EQ(EaScore(Line{{0, 200}, {400, 200}}, Line{{200, 0}, {200, 400}}, frame), 0.0);
  // Parallel, 40 px apart: S_d = 1 - 40 / 400 = 0.9, score 0.81.
  EXPECT_NEAR(EaScore(horizontal, Line{{0, 140}, {399, 140}}, frame), 0.81, 1e-12);
  // 45 degrees apart, same midpoint: S_theta = 0.5, score 0.25.
  EXPECT_NEAR(EaScore(Line{{100, 200}, {300, 200}}, Line{{100, 100}, {300, 300}}, frame), 0.25, 1e-12);
  // Angles wrap: -89 and +89 degrees are 2 degrees apart.
  const double a = 89 * M_PI / 180;
  const Line up{{200 - 100 * std::cos(a), 200 - 100 * std::sin(a)}, {200 + 100 * std::cos(a), 200 + 100 * std::sin(a)}};
  const Line down{{200 - 100 * std::cos(a), 200 + 100 * std::sin(a)}, {200 + 100 * std::cos(a), 200 - 100 * std::sin(a)}};
  EXPECT_NEAR(EaScore(up, down, frame), std::pow(1 - (2.0 / 90), 2), 1e-9);
}

TEST(MaximumMatching, FindsTheMaximumNotTheGreedyOne) {
  // Greedy would pair p0-g0 and leave p1 unmatched; the maximum is 2.
  EXPECT_EQ(MaximumMatching({{1, 1}, {1, 0}}), 2);
  EXPECT_EQ(MaximumMatching({{1, 1, 1}}), 1);
  EXPECT_EQ(MaximumMatching({{0, 0}, {0, 0}}), 0);
  EXPECT_EQ(MaximumMatching({}), 0);
  EXPECT_EQ(MaximumMatching({{0, 1, 0}, {1, 1, 0}, {0, 1, 1}}), 3);
}

// Random and hand-made data sets scored by tests/reference/metrics_reference.py
// (numpy + scipy's linear_sum_assignment).
TEST(LineMetrics, AgreeWithTheScipyReference) {
  const json cases = Cases();  // named: a range over Cases()[...] would refer into a destroyed temporary
  for (const json& c : cases["lines"]) {
    EaOptions options;
    options.frame400 = c["frame400"];
    LineCounts total;
    for (const json& image : c["images"]) {
      std::vector<Line> predicted, truth;
      for (const json& l : image["pred"]) predicted.push_back(LineOf(l));
      for (const json& l : image["gt"]) truth.push_back(LineOf(l));
      total.Merge(CountLineMatches(predicted, truth, {image["w"], image["h"]}, options));
    }
    const json& e = c["expected"];
    for (int k = 0; k < kEaThresholds; ++k) {
      ASSERT_EQ(total.tp[k], e["tp"][k].get<long long>()) << "tau index " << k;
      ASSERT_EQ(total.fp[k], e["fp"][k].get<long long>()) << "tau index " << k;
      ASSERT_EQ(total.fn[k], e["fn"][k].get<long long>()) << "tau index " << k;
    }
    const LineMetrics m = LineMetricsFrom(total);
    EXPECT_NEAR(m.mean_precision, e["mean_precision"].get<double>(), 1e-6);
    EXPECT_NEAR(m.mean_recall, e["mean_recall"].get<double>(), 1e-6);
    EXPECT_NEAR(m.mean_f, e["mean_f"].get<double>(), 1e-6);
    EXPECT_NEAR(m.f_at_95, e["f_at_95"].get<double>(), 1e-6);
  }
}

TEST(LineMetrics, NoPredictionsIsZeroNotNan) {
  LineCounts counts;
  counts.Merge(CountLineMatches({}, {Line{{0, 0}, {9, 9}}}, {10, 10}));
  const LineMetrics m = LineMetricsFrom(counts);
  EXPECT_EQ(m.mean_precision, 0);
  EXPECT_EQ(m.mean_recall, 0);
  EXPECT_EQ(m.mean_f, 0);
  EXPECT_EQ(counts.fn[0], 1);
}

TEST(ConfusionMatrix, AgreesWithTheNumpyReference) {
  const json cases = Cases();  // named: a range over Cases()[...] would refer into a destroyed temporary
  for (const json& c : cases["segmentation"]) {
    ConfusionMatrix matrix(c["classes"]);
    for (const json& image : c["images"]) {
      const int h = image["h"], w = image["w"];
      cv::Mat label(h, w, CV_8UC1), pred(h, w, CV_8UC1);
      for (int i = 0; i < h * w; ++i) {
        label.at<std::uint8_t>(i / w, i % w) = image["label"][i].get<int>();
        pred.at<std::uint8_t>(i / w, i % w) = image["pred"][i].get<int>();
      }
      matrix.Add(pred, label);
    }
    const std::vector<double> iou = matrix.IoU();
    for (size_t k = 0; k < iou.size(); ++k) {
      if (c["iou"][k].is_null()) EXPECT_TRUE(std::isnan(iou[k]));
      else EXPECT_NEAR(iou[k], c["iou"][k].get<double>(), 1e-12);
    }
    EXPECT_NEAR(matrix.MeanIoU(), c["miou"].get<double>(), 1e-12);
    EXPECT_NEAR(matrix.PixelAccuracy(), c["accuracy"].get<double>(), 1e-12);
  }
}

TEST(ConfusionMatrix, HandComputedAndBadLabels) {
  // Truth: 0 0 1 1 ignore; prediction: 0 1 1 1 0.
  cv::Mat truth = (cv::Mat_<std::uint8_t>(1, 5) << 0, 0, 1, 1, 255);
  cv::Mat pred = (cv::Mat_<std::uint8_t>(1, 5) << 0, 1, 1, 1, 0);
  ConfusionMatrix m(3);
  m.Add(pred, truth);
  const std::vector<double> iou = m.IoU();
  EXPECT_DOUBLE_EQ(iou[0], 1.0 / 2);  // tp 1, fn 1
  EXPECT_DOUBLE_EQ(iou[1], 2.0 / 3);  // tp 2, fp 1
  EXPECT_TRUE(std::isnan(iou[2]));    // absent class: not in the mean
  EXPECT_DOUBLE_EQ(m.MeanIoU(), (0.5 + 2.0 / 3) / 2);
  EXPECT_DOUBLE_EQ(m.PixelAccuracy(), 3.0 / 4);
  cv::Mat bad = (cv::Mat_<std::uint8_t>(1, 5) << 0, 7, 1, 1, 0);
  EXPECT_THROW(m.Add(pred, bad), InputError);
  EXPECT_THROW(m.Add(pred, cv::Mat(2, 2, CV_8UC1)), InputError);
}

TEST(SummarizeAbsolute, AgreesWithNumpy) {
  const json cases = Cases();  // named: a range over Cases()[...] would refer into a destroyed temporary
  for (const json& c : cases["summary"]) {
    const Summary s = SummarizeAbsolute(c["values"].get<std::vector<double>>());
    EXPECT_NEAR(s.median, c["median"].get<double>(), 1e-9);
    EXPECT_NEAR(s.mean, c["mean"].get<double>(), 1e-9);
    EXPECT_NEAR(s.p95, c["p95"].get<double>(), 1e-9);
  }
  EXPECT_EQ(SummarizeAbsolute({}).count, 0);
}

TEST(CenterlineErrorOf, IsPredictedMinusTrue) {
  const CenterlineError e = CenterlineErrorOf({12, 0.02, 3}, {10, 0.015, -1});
  EXPECT_DOUBLE_EQ(e.offset_px, 2);
  EXPECT_NEAR(e.offset, 0.005, 1e-15);
  EXPECT_DOUBLE_EQ(e.heading_deg, 4);
}

}  // namespace
}  // namespace agronav

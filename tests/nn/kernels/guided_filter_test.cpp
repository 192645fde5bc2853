#include "nn/kernels/guided_filter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "nn_test_support.hpp"

namespace agronav::nn {
namespace {

// He et al.'s algorithm, written out: every window's sums taken pixel by
// pixel in double (border pixels repeated), its 3x3 system solved by LU.
// Returns the filtered map; `means`, when given, gets the window means of
// the fits (CV_64FC4: a for the 3 channels, b).
cv::Mat BruteForceGuidedFilter(const cv::Mat& guide, const cv::Mat& map, int r, double eps,
                               cv::Mat* means = nullptr) {
  const int h = guide.rows, w = guide.cols;
  auto colour = [&](int y, int x) {
    const cv::Vec3b& c = guide.at<cv::Vec3b>(std::clamp(y, 0, h - 1), std::clamp(x, 0, w - 1));
    return cv::Vec3d(c[0], c[1], c[2]) / 255.0;
  };
  auto score = [&](int y, int x) { return static_cast<double>(map.at<float>(std::clamp(y, 0, h - 1), std::clamp(x, 0, w - 1))); };
  const double n = (2 * r + 1) * (2 * r + 1);
  std::vector<cv::Vec4d> model(static_cast<size_t>(h * w));  // a, b of the window centred on each pixel
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      cv::Vec3d mean_i, mean_ip;
      cv::Matx33d corr = cv::Matx33d::zeros();
      double mean_p = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const cv::Vec3d c = colour(y + dy, x + dx);
          const double p = score(y + dy, x + dx);
          mean_i += c / n, mean_ip += c * p / n, mean_p += p / n;
          corr += cv::Matx33d(c[0] * c[0], c[0] * c[1], c[0] * c[2], c[1] * c[0], c[1] * c[1], c[1] * c[2], c[2] * c[0],
                              c[2] * c[1], c[2] * c[2]) * (1 / n);
        }
      const cv::Matx33d cov = corr - cv::Matx33d(mean_i.val[0] * mean_i.val[0], mean_i.val[0] * mean_i.val[1],
                                                 mean_i.val[0] * mean_i.val[2], mean_i.val[1] * mean_i.val[0],
                                                 mean_i.val[1] * mean_i.val[1], mean_i.val[1] * mean_i.val[2],
                                                 mean_i.val[2] * mean_i.val[0], mean_i.val[2] * mean_i.val[1],
                                                 mean_i.val[2] * mean_i.val[2]) + cv::Matx33d::eye() * eps;
      const cv::Vec3d a = cov.solve(mean_ip - mean_i * mean_p, cv::DECOMP_LU);
      model[static_cast<size_t>(y * w + x)] = {a[0], a[1], a[2], mean_p - a.dot(mean_i)};
    }
  cv::Mat q(h, w, CV_32F);
  if (means) means->create(h, w, CV_64FC4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      cv::Vec4d mean_model;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          mean_model += model[static_cast<size_t>(std::clamp(y + dy, 0, h - 1) * w + std::clamp(x + dx, 0, w - 1))] / n;
      if (means) means->at<cv::Vec4d>(y, x) = mean_model;
      const cv::Vec3d c = colour(y, x);
      q.at<float>(y, x) = static_cast<float>(mean_model[0] * c[0] + mean_model[1] * c[1] + mean_model[2] * c[2] + mean_model[3]);
    }
  return q;
}

// The filtered map at the guide's own pixels: the fits' means evaluated
// with its colours, q = mean(a) . I + mean(b).
cv::Mat Filtered(const GuidedFilter& filter, const cv::Mat& guide, const cv::Mat& map) {
  std::vector<float> means(4 * map.total());
  filter.FitMeans(map, means.data());
  cv::Mat q(map.size(), CV_32F);
  for (int i = 0; i < static_cast<int>(map.total()); ++i) {
    const cv::Vec3b& c = guide.at<cv::Vec3b>(i / map.cols, i % map.cols);
    float v = means[3 * map.total() + i];
    for (int k = 0; k < 3; ++k) v += means[k * map.total() + i] * (c[k] / 255.0f);
    q.at<float>(i / map.cols, i % map.cols) = v;
  }
  return q;
}

// On every route the CPU runs (the loops are built per route).
class GuidedFilterRoute : public test::KernelRouteTest {};

TEST_P(GuidedFilterRoute, EqualsTheAlgorithmWrittenOut) {
  cv::RNG rng(11);
  cv::Mat guide(23, 31, CV_8UC3);
  rng.fill(guide, cv::RNG::UNIFORM, 0, 256);
  std::vector<cv::Mat> maps(3, cv::Mat());
  for (cv::Mat& m : maps) {
    m.create(guide.size(), CV_32F);
    rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  }
  for (const auto& [radius, eps] : std::vector<std::pair<int, double>>{{1, 1e-2}, {2, 1e-4}, {4, 1e-3}}) {
    const GuidedFilter filter(guide, radius, eps, GetParam());
    for (size_t k = 0; k < maps.size(); ++k) {
      const cv::Mat filtered = Filtered(filter, guide, maps[k]);
      const cv::Mat expected = BruteForceGuidedFilter(guide, maps[k], radius, eps);
      EXPECT_LT(cv::norm(filtered, expected, cv::NORM_INF), 2e-4) << "radius " << radius << " eps " << eps << " map " << k;
    }
  }
}

// The fits' window means themselves (what the labels evaluate at the
// frame's pixels), plane by plane, against the algorithm written out.
TEST_P(GuidedFilterRoute, FitMeansAreTheWindowMeansOfTheFits) {
  cv::RNG rng(12);
  cv::Mat guide(19, 27, CV_8UC3), map(19, 27, CV_32F);
  rng.fill(guide, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(guide, guide, cv::Size(5, 5), 1.5);  // correlated colours: larger, less even fits
  rng.fill(map, cv::RNG::UNIFORM, -1.0, 1.0);
  for (const auto& [radius, eps] : std::vector<std::pair<int, double>>{{1, 1e-2}, {3, 1e-3}}) {
    const GuidedFilter filter(guide, radius, eps, GetParam());
    std::vector<float> means(static_cast<size_t>(4 * map.total()));
    filter.FitMeans(map, means.data());
    cv::Mat expected;
    BruteForceGuidedFilter(guide, map, radius, eps, &expected);
    double worst = 0, largest = 0;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < static_cast<int>(map.total()); ++i) {
        const double want = expected.at<cv::Vec4d>(i / map.cols, i % map.cols)[k];
        worst = std::max(worst, std::abs(means[static_cast<size_t>(k) * map.total() + i] - want));
        largest = std::max(largest, std::abs(want));
      }
    EXPECT_GT(largest, 0.1) << "radius " << radius;  // the fits are not all near 0
    EXPECT_LT(worst, 1e-4 * std::max(1.0, largest)) << "radius " << radius << " eps " << eps;
  }
}

INSTANTIATE_TEST_SUITE_P(Routes, GuidedFilterRoute, test::EveryKernelRoute(), test::KernelRouteName);

// A blurred step of the scores over a sharp step of colour comes back sharp:
// what the filter is for (a network's smooth edge on the image's edge).
TEST(GuidedFilter, ASmoothScoreEdgeFollowsTheGuidesSharpEdge) {
  const int w = 40, edge = 17;
  cv::Mat guide(8, w, CV_8UC3), score(8, w, CV_32F);
  for (int x = 0; x < w; ++x) {
    guide.col(x).setTo(x < edge ? cv::Scalar(40, 90, 60) : cv::Scalar(60, 160, 70));
    score.col(x).setTo(1.0 / (1.0 + std::exp(-(x - edge + 0.5) / 3.0)));  // 0.5 between the edge's two pixels
  }
  const cv::Mat q = Filtered(GuidedFilter(guide, 4, 1e-4), guide, score);
  for (int x = 0; x < w; ++x) EXPECT_EQ(q.at<float>(4, x) > 0.5f, x >= edge) << x;  // the label's edge is the colour's
  // Across the colour edge the scores jump 0.08 (0.46 to 0.54) before, and
  // by over 0.3 after (0.32 to 0.68: each side keeps its windows' mean).
  EXPECT_LT(score.at<float>(4, edge) - score.at<float>(4, edge - 1), 0.09);
  EXPECT_GT(q.at<float>(4, edge) - q.at<float>(4, edge - 1), 0.3);
}

TEST(GuidedFilter, ABadGuideOrMapIsRefusedWithTheReason) {
  const cv::Mat guide(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_THROW(GuidedFilter(cv::Mat(4, 4, CV_8UC1), 4, 1e-4), InputError);
  EXPECT_THROW(GuidedFilter(cv::Mat(), 4, 1e-4), InputError);
  EXPECT_THROW(GuidedFilter(guide, 0, 1e-4), ConfigError);
  EXPECT_THROW(GuidedFilter(guide, 2, 0), ConfigError);
  const GuidedFilter filter(guide, 4, 1e-4);
  cv::Mat wrong_size(4, 5, CV_32F, cv::Scalar(0)), wrong_type(4, 4, CV_64F, cv::Scalar(0));
  std::vector<float> means(4 * 20);
  EXPECT_THROW(filter.FitMeans(wrong_size, means.data()), InputError);
  EXPECT_THROW(filter.FitMeans(wrong_type, means.data()), InputError);
  // Its planes are this thread's buffers: a second filter at once would share them.
  EXPECT_THROW(GuidedFilter(guide, 4, 1e-4), std::logic_error);
}

}  // namespace
}  // namespace agronav::nn

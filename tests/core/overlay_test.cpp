#include "agronav/overlay.hpp"

#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

TEST(Overlay, IsTheTruncatedEqualWeightBlend) {
  cv::Mat frame(37, 53, CV_8UC3), colour(37, 53, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat out = Overlay(frame, colour);
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        // The reference: uint8(0.5 * img + 0.5 * colour) in floating point.
        const double blend = 0.5 * frame.at<cv::Vec3b>(y, x)[c] + 0.5 * colour.at<cv::Vec3b>(y, x)[c];
        ASSERT_EQ(out.at<cv::Vec3b>(y, x)[c], static_cast<int>(blend)) << y << "," << x;
      }
  // The odd sum case truncates: (255 + 0) / 2 = 127.
  cv::Mat white(1, 1, CV_8UC3, cv::Scalar(255, 255, 255)), black(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_EQ(Overlay(white, black).at<cv::Vec3b>(0, 0), cv::Vec3b(127, 127, 127));
}

TEST(Overlay, LabelsAreColouredWithThePalette) {
  cv::Mat frame(2, 2, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat labels(2, 2, CV_8UC1, cv::Scalar(adaptation::kSky));
  const cv::Mat out = OverlayLabels(frame, labels, ClassSet::kAdaptation);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 1), cv::Vec3b((100 + 180) / 2, (100 + 130) / 2, (100 + 70) / 2));
}

// The one pass is the blend of the coloured mask, for every label value
// (those past the palette black), at a width that is no multiple of 8.
TEST(Overlay, LabelsInOnePassEqualTheBlendOfTheColouredMask) {
  cv::Mat frame(19, 37, CV_8UC3), labels(19, 37, CV_8UC1);
  cv::RNG rng(6);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  rng.fill(labels, cv::RNG::UNIFORM, 0, 256);
  labels.at<std::uint8_t>(0, 0) = 255;
  for (const ClassSet set : {ClassSet::kAdaptation, ClassSet::kAgroscapes}) {
    const cv::Mat expected = Overlay(frame, ColorizeMask(labels, set));
    EXPECT_EQ(cv::norm(OverlayLabels(frame, labels, set), expected, cv::NORM_INF), 0.0);
  }
}

TEST(Overlay, RejectsMismatchedInputs) {
  EXPECT_THROW(Overlay(cv::Mat(2, 2, CV_8UC3), cv::Mat(3, 2, CV_8UC3)), InputError);
  EXPECT_THROW(Overlay(cv::Mat(2, 2, CV_8UC1), cv::Mat(2, 2, CV_8UC3)), InputError);
  EXPECT_THROW(OverlayLabels(cv::Mat(2, 2, CV_8UC3), cv::Mat(2, 3, CV_8UC1), ClassSet::kAdaptation), InputError);
  EXPECT_THROW(OverlayLabels(cv::Mat(2, 2, CV_8UC3), cv::Mat(2, 2, CV_8UC3), ClassSet::kAdaptation), InputError);
}

}  // namespace
}  // namespace agronav

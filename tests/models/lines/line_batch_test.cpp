// The networks' input batch: the table route must give the reference
// normalization's values bit for bit, in either layout.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "models/lines/line_model_file.hpp"
#include "models/lines/nn/line_network.hpp"

namespace agronav {
namespace {

torch::Tensor Reference(const std::vector<cv::Mat>& images) {
  std::vector<torch::Tensor> rgb;
  for (const cv::Mat& bgr : images) {
    cv::Mat converted;
    cv::cvtColor(bgr, converted, cv::COLOR_BGR2RGB);
    rgb.push_back(torch::from_blob(converted.data, {converted.rows, converted.cols, 3}, torch::kUInt8).clone());
  }
  return nn::NormalizeForLines(torch::stack(rgb).permute({0, 3, 1, 2}));
}

TEST(LineBatch, EqualsTheReferenceNormalizationBitForBit) {
  cv::RNG rng(5);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 2; ++i) {
    cv::Mat bgr(37, 53, CV_8UC3);
    rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
    images.push_back(bgr);
  }
  images[0].at<cv::Vec3b>(0, 0) = {0, 128, 255};  // both ends of the range
  const torch::Tensor want = Reference(images);
  for (const bool channels_last : {true, false}) {
    const torch::Tensor got = LineBatch(images, channels_last);
    EXPECT_EQ(got.sizes(), want.sizes());
    EXPECT_TRUE(got.is_contiguous(channels_last ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous));
    EXPECT_TRUE(torch::equal(got, want)) << "channels_last " << channels_last;
  }
}

TEST(LineBatch, ImagesOfAnotherSizeOrTypeAreRefused) {
  const std::vector<cv::Mat> sizes = {cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(1)), cv::Mat(8, 9, CV_8UC3)};
  EXPECT_THROW(LineBatch(sizes, true), InputError);
  const std::vector<cv::Mat> gray = {cv::Mat(8, 8, CV_8UC1, cv::Scalar::all(1))};
  EXPECT_THROW(LineBatch(gray, true), InputError);
}

}  // namespace
}  // namespace agronav

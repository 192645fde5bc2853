// The model committed under models/ still loads and still does its job.
#include <gtest/gtest.h>

#include "agronav/precision.hpp"

#include "agronav/segmenter.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/metrics.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

TEST(ShippedModel, SegMobileNetV3SmallFindsVegetationOnRealImages) {
  const std::string path = std::string(AGRONAV_SOURCE_DIR) + "/models/seg-mobilenetv3-small.agronav";
  const auto segmenter = LearnedSegmenter::Load(path);
  EXPECT_EQ(segmenter->info().architecture, "mobilenetv3-small-lraspp");
  EXPECT_EQ(segmenter->info().classes, ClassSet::kAdaptation);
  // Six CWFID test images; the card reports vegetation IoU 0.79 on all 21.
  const auto data = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "test"});
  ConfusionMatrix matrix(2);
  for (size_t i = 0; i < data->size(); i += 4) {
    const SegSample sample = data->Get(i);
    matrix.Add(VegetationLabels(segmenter->Segment(sample.image), ClassSet::kAdaptation),
               VegetationLabels(sample.labels, data->classes()));
  }
  EXPECT_GT(matrix.IoU()[1], 0.7);
}

TEST(ShippedModel, BFloat16LabelsAgreeWithFloat32OnRealImages) {
  if (!CpuHasBFloat16()) GTEST_SKIP() << "no bfloat16 units on this route: bf16 runs fp32 (precision.hpp)";
  const std::string path = std::string(AGRONAV_SOURCE_DIR) + "/models/seg-mobilenetv3-small.agronav";
  SegmenterOptions low;
  low.precision = Precision::kBFloat16;
  const auto fp32 = LearnedSegmenter::Load(path), bf16 = LearnedSegmenter::Load(path, low);
  const auto data = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "test"});
  ConfusionMatrix agreement(static_cast<int>(fp32->info().num_classes));
  for (size_t i = 1; i < data->size(); i += 4) {
    const SegSample sample = data->Get(i);
    agreement.Add(bf16->Segment(sample.image), fp32->Segment(sample.image));
  }
  EXPECT_GT(agreement.PixelAccuracy(), 0.98);
}

// int8: calibrated on CWFID training images, the shipped model's labels on
// test images agree with float32's, and vegetation is still found. An
// uncalibrated model refuses int8 with a message that says what to do.
TEST(ShippedModel, Int8LabelsAgreeWithFloat32OnRealImages) {
  if (!CpuHasInt8DotProducts()) GTEST_SKIP() << "no int8 dot products (VNNI) on this route: int8 runs as float";
  const std::string path = std::string(AGRONAV_SOURCE_DIR) + "/models/seg-mobilenetv3-small.agronav";
  SegmenterOptions int8;
  int8.precision = Precision::kInt8;
  test::ExpectInputError([&](const std::string& p) { LearnedSegmenter::Load(p, int8); }, path, "agronav quantize");
  const auto train = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "train"});
  std::vector<cv::Mat> frames;
  for (size_t i = 0; i < train->size(); i += 5) frames.push_back(train->Get(i).image);
  const std::string calibrated = test::ScratchDir() + "/small-int8.agronav";
  EXPECT_GT(QuantizeSegModel(path, frames, 640, calibrated), 30);
  const auto fp32 = LearnedSegmenter::Load(path), quantized = LearnedSegmenter::Load(calibrated, int8);
  EXPECT_GT(quantized->info().int8_layers, 30);
  const auto data = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "test"});
  ConfusionMatrix agreement(static_cast<int>(fp32->info().num_classes)), vegetation(2);
  for (size_t i = 0; i < data->size(); i += 4) {
    const SegSample sample = data->Get(i);
    const cv::Mat labels = quantized->Segment(sample.image);
    agreement.Add(labels, fp32->Segment(sample.image));
    vegetation.Add(VegetationLabels(labels, ClassSet::kAdaptation), VegetationLabels(sample.labels, data->classes()));
  }
  EXPECT_GT(agreement.PixelAccuracy(), 0.95);
  EXPECT_GT(vegetation.IoU()[1], 0.7);
}

}  // namespace
}  // namespace agronav

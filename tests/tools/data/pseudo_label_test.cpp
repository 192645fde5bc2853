#include "agronav/tools/pseudo_label.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/tools/datasets.hpp"
#include "models/seg/model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;

TEST(ConfidentLabels, UnsurePixelsBecomeIgnore) {
  const cv::Mat labels = (cv::Mat_<std::uint8_t>(1, 4) << 0, 1, 2, 3);
  const cv::Mat confidence = (cv::Mat_<float>(1, 4) << 0.95f, 0.5f, 0.9f, 0.89f);
  const cv::Mat out = ConfidentLabels(labels, confidence, 0.9);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<std::uint8_t>(0, 1), 255);
  EXPECT_EQ(out.at<std::uint8_t>(0, 2), 2);  // at the threshold: kept
  EXPECT_EQ(out.at<std::uint8_t>(0, 3), 255);
}

TEST(ConfidentLabels, AClassCanHaveItsOwnThreshold) {
  // Labels 0 1 1 2 1; vegetation (1) needs only 0.6, the rest 0.9.
  const cv::Mat labels = (cv::Mat_<std::uint8_t>(1, 5) << 0, 1, 1, 2, 1);
  const cv::Mat confidence = (cv::Mat_<float>(1, 5) << 0.7f, 0.7f, 0.59f, 0.95f, 0.95f);
  const cv::Mat out = ConfidentLabels(labels, confidence, 0.9, {{1, 0.6}});
  const std::vector<int> expected = {255, 1, 255, 2, 1};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out.at<std::uint8_t>(0, i), expected[i]) << i;
  // A class threshold above the global one is stricter for that class.
  const cv::Mat strict = ConfidentLabels(labels, confidence, 0.5, {{2, 0.99}});
  EXPECT_EQ(strict.at<std::uint8_t>(0, 3), 255);
  EXPECT_EQ(strict.at<std::uint8_t>(0, 0), 0);
}

TEST(SelectPseudoLabels, ByConfidentShareOrTopFraction) {
  std::vector<PseudoLabelScore> scores = {{"a", "", 0.95, 0.90}, {"b", "", 0.70, 0.40}, {"c", "", 0.85, 0.80},
                                          {"d", "", 0.99, 0.79}};
  PseudoLabelOptions options;
  options.min_confident_share = 0.8;
  SelectPseudoLabels(scores, options);
  EXPECT_TRUE(scores[0].kept);
  EXPECT_FALSE(scores[1].kept);
  EXPECT_TRUE(scores[2].kept);  // exactly at the share
  EXPECT_FALSE(scores[3].kept);
  options.keep_top_fraction = 0.5;  // the two most confident: d, a
  SelectPseudoLabels(scores, options);
  EXPECT_TRUE(scores[3].kept);
  EXPECT_TRUE(scores[0].kept);
  EXPECT_FALSE(scores[2].kept);
  EXPECT_FALSE(scores[1].kept);
  options.keep_top_fraction = 2;
  EXPECT_THROW(options.Validate(), ConfigError);
}

TEST(PseudoLabel, WritesATrainableSetAndAReport) {
  const std::string dir = test::ScratchDir();
  torch::manual_seed(5);
  SegModel model = NewSegModel("mobilenetv3-small-lraspp", ClassSet::kAdaptation, 8);
  SaveSegModel(model, dir + "/teacher.agronav");
  fs::create_directories(dir + "/frames");
  for (int i = 0; i < 5; ++i)
    cv::imwrite(dir + "/frames/" + std::to_string(i) + ".png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(20 * i, 100, 50)));
  const auto teacher = LearnedSegmenter::Load(dir + "/teacher.agronav", {64, true, true});
  PseudoLabelOptions options;
  options.output_dir = dir + "/pseudo";
  options.show_progress = false;
  options.keep_top_fraction = 0.4;
  const PseudoLabelReport r = PseudoLabel(*teacher, dir + "/frames", options);
  ASSERT_EQ(r.scores.size(), 5u);
  EXPECT_EQ(r.kept, 2);
  EXPECT_TRUE(fs::exists(r.csv));
  EXPECT_TRUE(fs::exists(r.contact_sheet));
  // The kept images form the train split of an Agroscapes set.
  const auto set = OpenSegDataset({"agroscapes", dir + "/pseudo", "train"});
  EXPECT_EQ(set->size(), 2u);
  // Every label is a class or ignore, and ignore is where the teacher was unsure.
  for (const PseudoLabelScore& s : r.scores) {
    const cv::Mat labels = ReadLabelImage(dir + "/pseudo/labels/" + s.id + ".png");
    const double ignored = cv::countNonZero(labels == 255) / double(labels.total());
    EXPECT_NEAR(ignored, 1 - s.confident_share, 1e-9) << s.id;
  }
  // Class thresholds by name: 0 for every class keeps every pixel, whatever
  // the global threshold; a name the teacher does not have is an error.
  options.confidence_threshold = 1.0;
  for (const ClassInfo& c : Classes(ClassSet::kAdaptation)) options.class_thresholds[c.name] = 0.0;
  for (const PseudoLabelScore& s : PseudoLabel(*teacher, dir + "/frames", options).scores)
    EXPECT_DOUBLE_EQ(s.confident_share, 1.0) << s.id;
  options.class_thresholds = {{"tree", 0.5}};
  try {
    PseudoLabel(*teacher, dir + "/frames", options);
    ADD_FAILURE() << "an unknown class name was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tree"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vegetation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agronav

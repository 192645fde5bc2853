#include "agronav/tools/seg_training.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/tools/datasets.hpp"
#include "models/seg/model_file.hpp"
#include "test_support.hpp"
#include "tools/train/seg_augment.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Augment, ImageAndLabelsStayAlignedThroughScaleCropAndFlip) {
  // Left half red = class 1, right half blue = class 2.
  cv::Mat image(60, 80, CV_8UC3, cv::Scalar(255, 0, 0)), labels(60, 80, CV_8UC1, cv::Scalar(2));
  image.colRange(0, 40).setTo(cv::Scalar(0, 0, 255));
  labels.colRange(0, 40).setTo(1);
  AugmentOptions o;
  o.crop_height = 48;
  o.crop_width = 48;
  o.photometric = false;
  o.scale_min = 0.5;
  o.scale_max = 1.5;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Random random(seed);
    cv::Mat rgb, lab;
    Augment(image, labels, o, random, rgb, lab);
    ASSERT_EQ(rgb.size(), cv::Size(48, 48));
    ASSERT_EQ(lab.size(), cv::Size(48, 48));
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x) {
        const std::uint8_t l = lab.at<std::uint8_t>(y, x);
        const cv::Vec3b p = rgb.at<cv::Vec3b>(y, x);  // RGB
        if (l == 255) {
          ASSERT_EQ(p, cv::Vec3b(0, 0, 0)) << "padding";
        } else if (p[0] > 200) {
          ASSERT_EQ(l, 1) << seed;  // pure red pixels (not the blended seam)
        } else if (p[2] > 200) {
          ASSERT_EQ(l, 2) << seed;
        }
      }
  }
}

TEST(Augment, SameSeedSameCrop) {
  cv::Mat image(64, 64, CV_8UC3), labels(64, 64, CV_8UC1);
  cv::randu(image, 0, 255);
  cv::randu(labels, 0, 3);
  AugmentOptions o;
  o.crop_height = o.crop_width = 32;
  cv::Mat a, b, la, lb;
  Random r1(7), r2(7);
  Augment(image, labels, o, r1, a, la);
  Augment(image, labels, o, r2, b, lb);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(la, lb, cv::NORM_INF), 0);
}

// Eight small crops of real CWFID images with their plant masks, in the
// Agroscapes layout (written by the test).
std::string MakeTinySet(const std::string& root) {
  fs::create_directories(root + "/images");
  fs::create_directories(root + "/labels");
  const auto cwfid = OpenSegDataset({"cwfid", test::SharedData("cwfid"), "train"});
  for (int i = 0; i < 8; ++i) {
    const SegSample s = cwfid->Get(i * 3);
    cv::Mat image, labels;
    cv::resize(s.image, image, cv::Size(96, 72), 0, 0, cv::INTER_AREA);
    cv::resize(s.labels, labels, cv::Size(96, 72), 0, 0, cv::INTER_NEAREST);
    const std::string stem = std::to_string(i);
    cv::imwrite(root + "/images/" + stem + ".png", image);
    cv::imwrite(root + "/labels/" + stem + ".png", labels);
  }
  return root;
}

SegTrainConfig TinyConfig(const std::string& data, const std::string& out, int iterations) {
  SegTrainConfig c;
  c.architecture = "mobilenetv3-small-lraspp";
  c.classes = ClassSet::kAdaptation;
  SegTrainStage stage;
  stage.iterations = iterations;
  stage.lr = 0.05;
  stage.sources = {{"agroscapes:" + data, 1.0}};
  c.stages = {stage};
  c.batch_size = 4;
  c.crop_height = c.crop_width = 64;
  c.scale_min = c.scale_max = 1.0;
  c.photometric = false;
  c.checkpoint_every = 2;
  c.validate_every = 1000;
  c.output_dir = out;
  return c;
}

TEST(TrainSegmentation, ResumingEqualsTrainingWithoutInterruption) {
  const std::string dir = test::ScratchDir();
  const std::string data = MakeTinySet(dir + "/data");
  TrainRun quiet;
  quiet.show_progress = false;
  TrainSegmentation(TinyConfig(data, dir + "/straight", 4), quiet);

  TrainRun first = quiet;
  first.stop_after = 2;
  const TrainSummary half = TrainSegmentation(TinyConfig(data, dir + "/resumed", 4), first);
  EXPECT_EQ(half.iterations, 2);
  TrainRun second = quiet;
  second.resume = true;
  TrainSegmentation(TinyConfig(data, dir + "/resumed", 4), second);

  const SegModel a = LoadSegModel(dir + "/straight/last.agronav"), b = LoadSegModel(dir + "/resumed/last.agronav");
  const auto pa = a.network->named_parameters(), pb = b.network->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  for (const auto& buffer : a.network->named_buffers())
    EXPECT_TRUE(torch::equal(buffer.value(), b.network->named_buffers()[buffer.key()])) << buffer.key();
  // The resumed log continues the first one.
  std::ifstream log(dir + "/resumed/train_log.csv");
  std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_THAT(text, HasSubstr("\n4,"));

  // Another config does not resume this checkpoint.
  SegTrainConfig other = TinyConfig(data, dir + "/resumed", 4);
  other.seed = 99;
  EXPECT_THROW(TrainSegmentation(other, second), ConfigError);
}

TEST(TrainSegmentation, OverfitsAHandfulOfRealCrops) {
  const std::string dir = test::ScratchDir();
  const std::string data = MakeTinySet(dir + "/data");
  SegTrainConfig config = TinyConfig(data, dir + "/run", 80);
  config.checkpoint_every = 80;
  config.validation = {"agroscapes:" + data};
  config.validate_every = 80;
  config.validation_width = 96;
  TrainRun quiet;
  quiet.show_progress = false;
  const TrainSummary s = TrainSegmentation(config, quiet);
  EXPECT_TRUE(fs::exists(s.curve));
  EXPECT_TRUE(fs::exists(s.best_model));

  // Pixel accuracy on the training images themselves.
  const auto segmenter = LearnedSegmenter::Load(s.last_model, {96, true, true});
  const auto set = OpenSegDataset({"agroscapes", data, ""});
  long long correct = 0, total = 0;
  for (size_t i = 0; i < set->size(); ++i) {
    const SegSample sample = set->Get(i);
    const cv::Mat truth = RemapLabels(sample.labels, AgroscapesToAdaptation());
    const cv::Mat predicted = segmenter->Segment(sample.image);
    correct += cv::countNonZero(predicted == truth);
    total += static_cast<long long>(truth.total());
  }
  EXPECT_GT(static_cast<double>(correct) / total, 0.9);
}

// The paper's pre-training: Cityscapes reorganized to the Agronav classes,
// then fine-tuning; here on a tiny fake Cityscapes folder made by the test.
TEST(TrainSegmentation, PretrainsOnCityscapesThenFineTunes) {
  const std::string dir = test::ScratchDir();
  const std::string city = dir + "/cityscapes";
  fs::create_directories(city + "/gtFine/train/ulm");
  fs::create_directories(city + "/leftImg8bit/train/ulm");
  for (int i = 0; i < 3; ++i) {
    cv::Mat ids(64, 96, CV_8UC1, cv::Scalar(7));  // road -> soil
    ids.rowRange(0, 20).setTo(23);                 // sky
    ids(cv::Rect(10 + 20 * i, 30, 20, 30)).setTo(24);  // person -> human
    ids(cv::Rect(60, 25, 30, 20)).setTo(21);       // vegetation
    cv::Mat image(64, 96, CV_8UC3, cv::Scalar(128, 64, 128));
    image.rowRange(0, 20).setTo(cv::Scalar(180, 130, 70));
    cv::imwrite(city + "/gtFine/train/ulm/ulm_00000" + std::to_string(i) + "_000019_gtFine_labelIds.png", ids);
    cv::imwrite(city + "/leftImg8bit/train/ulm/ulm_00000" + std::to_string(i) + "_000019_leftImg8bit.png", image);
  }
  SegTrainConfig config = TinyConfig(MakeTinySet(dir + "/data"), dir + "/run", 2);
  SegTrainStage pretrain;
  pretrain.name = "cityscapes";
  pretrain.iterations = 2;
  pretrain.sources = {{"cityscapes:" + city + ":train", 1.0}};
  config.stages.insert(config.stages.begin(), pretrain);
  TrainRun quiet;
  quiet.show_progress = false;
  const TrainSummary s = TrainSegmentation(config, quiet);
  EXPECT_EQ(s.iterations, 4);
  std::ifstream log(s.log);
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find(",cityscapes,"), std::string::npos);
  EXPECT_NE(text.find(",train,"), std::string::npos);
}

TEST(LoadSegTrainConfig, TheShippedRecipeLoads) {
  const SegTrainConfig c = LoadSegTrainConfig(std::string(AGRONAV_SOURCE_DIR) + "/configs/train_seg_mobilenetv3.yaml");
  EXPECT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.architecture, "mobilenetv3-large-lraspp");
}

TEST(LoadSegTrainConfig, ReadsStagesAndNamesBadKeys) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/ok.yaml") << "architecture: mobilenetv3-large-lraspp\nclasses: agroscapes\n"
                                     "stages:\n  - name: pseudo\n    iterations: 100\n    sources:\n"
                                     "      - {dataset: 'agroscapes:a', weight: 2}\n      - {dataset: 'cwfid:b:train'}\n"
                                     "  - name: manual\n    iterations: 50\n    lr: 0.005\n    sources: [{dataset: 'agroscapes:c'}]\n"
                                     "crop: [128, 192]\noptimizer: {momentum: 0.8}\n";
  const SegTrainConfig c = LoadSegTrainConfig(dir + "/ok.yaml");
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[0].sources.size(), 2u);
  EXPECT_DOUBLE_EQ(c.stages[0].sources[0].weight, 2);
  EXPECT_DOUBLE_EQ(c.stages[1].lr, 0.005);
  EXPECT_EQ(c.crop_width, 192);
  EXPECT_DOUBLE_EQ(c.momentum, 0.8);
  EXPECT_EQ(c.classes, ClassSet::kAgroscapes);

  auto expect = [&](const std::string& text, const std::string& problem) {
    std::ofstream(dir + "/bad.yaml") << text;
    try {
      LoadSegTrainConfig(dir + "/bad.yaml");
      FAIL() << text;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(problem));
    }
  };
  expect("stages: [{iterations: 5, sources: [{weight: 1}]}]\n", "stages[0].sources[0].dataset");
  expect("stages: [{iterations: 5, sources: [{dataset: x}], lrr: 1}]\n", "stages[0].lrr");
  expect("stages: []\n", "stages");
  expect("stages: [{sources: [{dataset: x}]}]\ncrop: [1]\n", "crop");
  expect("stages: [{sources: [{dataset: x}]}]\nclass_weights: [1, 2]\n", "class_weights");
}

}  // namespace
}  // namespace agronav

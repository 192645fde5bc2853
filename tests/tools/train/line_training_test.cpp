#include "agronav/tools/line_training.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/metrics.hpp"
#include "agronav/tools/synth.hpp"
#include "core/random.hpp"
#include "models/lines/line_model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Noisy dark images, each with one bright border-to-border line, in the NKL
// layout (<stem>.jpg + <stem>.txt); written by the test.
std::string MakeDrawnLines(const std::string& root, int count, std::uint64_t seed) {
  fs::create_directories(root);
  Random random(seed);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(64, 64, CV_8UC3);
    cv::randu(image, 0, 60);
    const bool steep = random.Next() & 1;
    const double a = random.Uniform(5, 58), b = random.Uniform(5, 58);
    const Line line = steep ? Line{{a, 0}, {b, 63}} : Line{{0, a}, {63, b}};
    cv::line(image, cv::Point(int(line.p1.x), int(line.p1.y)), cv::Point(int(line.p2.x), int(line.p2.y)),
             cv::Scalar(230, 230, 230), 2);
    const std::string stem = root + "/" + std::to_string(i);
    cv::imwrite(stem + ".png", image);
    std::ofstream(stem + ".txt") << "1 " << line.p1.x << " " << line.p1.y << " " << line.p2.x << " " << line.p2.y << "\n";
  }
  return root;
}

LineTrainConfig TinyConfig(const std::string& data, const std::string& out, int iterations) {
  LineTrainConfig c;
  c.backbone = "mobilenetv2";
  c.numangle = 32;
  c.numrho = 32;
  c.input = {64, 64};
  c.train = {"nkl:" + data};
  c.iterations = iterations;
  c.batch_size = 4;
  c.lr = 2e-3;
  c.checkpoint_every = 2;
  c.validate_every = 1000;
  c.output_dir = out;
  return c;
}

TEST(TrainLines, ResumingEqualsTrainingWithoutInterruption) {
  const std::string dir = test::ScratchDir();
  const std::string data = MakeDrawnLines(dir + "/data", 6, 1);
  TrainRun quiet;
  quiet.show_progress = false;
  TrainLines(TinyConfig(data, dir + "/straight", 4), quiet);
  TrainRun first = quiet;
  first.stop_after = 2;
  EXPECT_EQ(TrainLines(TinyConfig(data, dir + "/resumed", 4), first).iterations, 2);
  TrainRun second = quiet;
  second.resume = true;
  EXPECT_EQ(TrainLines(TinyConfig(data, dir + "/resumed", 4), second).iterations, 4);

  const LineModel a = LoadLineModel(dir + "/straight/last.agronav"), b = LoadLineModel(dir + "/resumed/last.agronav");
  for (const auto& p : a.network->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), b.network->named_parameters()[p.key()])) << p.key();
  for (const auto& buffer : a.network->named_buffers())
    EXPECT_TRUE(torch::equal(buffer.value(), b.network->named_buffers()[buffer.key()])) << buffer.key();
  EXPECT_EQ(a.info.line_kind, "boundary");  // the NKL reader's kind
  EXPECT_EQ(a.info.input_kind, "raw");

  LineTrainConfig other = TinyConfig(data, dir + "/resumed", 4);
  other.lr = 1e-3;
  try {
    TrainLines(other, second);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("another config"));
  }
}

TEST(TrainLines, PriorBiasStartsTheFusionAtTheTargetsMeanLogit) {
  const std::string dir = test::ScratchDir();
  const std::string data = MakeDrawnLines(dir + "/data", 6, 4);
  // The expected prior, from the public label functions: the mean bin value
  // of every training target.
  const HoughGrid grid{{64, 64}, 32, 32};
  const auto set = OpenLineDataset({"nkl", data, ""});
  double sum = 0;
  for (size_t i = 0; i < set->size(); ++i) {
    const LineSample sample = set->Get(i);
    sum += cv::mean(HoughLabelMap(LinesToGridImage(sample.lines, {64, 64}, grid), grid))[0];
  }
  const double prior = sum / static_cast<double>(set->size());
  ASSERT_GT(prior, 0.001);
  ASSERT_LT(prior, 0.2);

  TrainRun quiet;
  quiet.show_progress = false;
  auto fusion_bias = [&](bool prior_bias, const std::string& out) {
    LineTrainConfig c = TinyConfig(data, dir + out, 1);
    c.lr = 1e-9;  // one step that leaves the start as it was
    c.prior_bias = prior_bias;
    TrainLines(c, quiet);
    return LoadLineModel(dir + out + "/last.agronav").network->named_parameters()["fusion.bias"].item<double>();
  };
  EXPECT_NEAR(fusion_bias(true, "/prior"), std::log(prior / (1 - prior)), 4e-3);  // fp16 in the file
  // libtorch's default: uniform within 1/sqrt(fan in) = 1/sqrt(4 * 32).
  EXPECT_LT(std::abs(fusion_bias(false, "/default")), 1 / std::sqrt(128.0) + 1e-3);
}

TEST(TrainLines, ATinyModelLearnsToFindDrawnLines) {
  // The whole recipe end to end: labels, loss, flips, decoding. The best
  // model must beat the untrained start on held-out drawn lines.
  const std::string dir = test::ScratchDir();
  const std::string train = MakeDrawnLines(dir + "/train", 48, 2);
  const std::string val = MakeDrawnLines(dir + "/val", 16, 3);
  LineTrainConfig c = TinyConfig(train, dir + "/run", 150);
  c.validation = {"nkl:" + val};
  c.validate_every = 50;
  c.threshold = 0.3;
  TrainRun quiet;
  quiet.show_progress = false;
  const TrainSummary s = TrainLines(c, quiet);
  ASSERT_FALSE(s.best_model.empty());

  const auto detector = LearnedLineDetector::Load(s.best_model, LineDetectorOptions{{0.3, 0}});
  const auto set = OpenLineDataset({"nkl", val, ""});
  LineCounts counts;
  for (size_t i = 0; i < set->size(); ++i) {
    const LineSample sample = set->Get(i);
    std::vector<Line> found;
    for (const ScoredLine& l : detector->Detect(sample.image)) found.push_back(l.line);
    counts.Merge(CountLineMatches(found, sample.lines, {64, 64}));
  }
  const LineMetrics m = LineMetricsFrom(counts);
  EXPECT_NEAR(m.mean_f, s.best_metric, 0.05);  // the detector decodes as validation does
  EXPECT_GT(m.mean_f, 0.7) << "P " << m.mean_precision << " R " << m.mean_recall;
}

TEST(TrainLines, OverlaysFromTheDataSetsOwnClassMasks) {
  const std::string dir = test::ScratchDir();
  SynthOptions synth;
  synth.output_dir = dir + "/set";
  synth.count = 4;
  synth.size = {96, 64};
  synth.show_progress = false;
  WriteSynthDataset(synth);
  TrainRun quiet;
  quiet.show_progress = false;
  LineTrainConfig c = TinyConfig("", dir + "/gt", 1);
  c.train = {"synth:" + dir + "/set"};
  c.input_kind = "overlay";
  c.overlay_method = "labels";
  EXPECT_EQ(TrainLines(c, quiet).iterations, 1);
  EXPECT_EQ(LoadLineModel(dir + "/gt/last.agronav").info.input_kind, "overlay");
  // A set without class masks says so, naming itself.
  c.train = {"nkl:" + MakeDrawnLines(dir + "/drawn", 2, 6)};
  c.output_dir = dir + "/nkl";
  try {
    TrainLines(c, quiet);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("drawn"));
    EXPECT_THAT(e.what(), HasSubstr("class masks"));
  }
}

TEST(LineTrainConfig, BadConfigsNameTheField) {
  const std::string dir = test::ScratchDir();
  auto expect = [&](const std::string& yaml, const std::string& problem) {
    std::ofstream(dir + "/c.yaml") << yaml;
    try {
      LoadLineTrainConfig(dir + "/c.yaml");
      FAIL() << yaml;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(dir + "/c.yaml"));
      EXPECT_THAT(e.what(), HasSubstr(problem));
    }
  };
  expect("train: [\"sel:x\"]\nbackbone_typo: resnet18\n", "backbone_typo");
  expect("iterations: 10\n", "train");
  expect("train: [\"sel:x\"]\ninput: overlay\noverlay: {method: learned}\n", "overlay.seg_model");
  expect("train: [\"sel:x\"]\ninput: mask\n", "input");
  expect("train: [\"sel:x\"]\ninput_size: [400]\n", "input_size");
  std::ofstream(dir + "/ok.yaml") << "train: [\"sel:x\"]\nbackbone: resnet18\ninput_size: [320, 480]\nnumrho: 64\n";
  const LineTrainConfig ok = LoadLineTrainConfig(dir + "/ok.yaml");
  EXPECT_EQ(ok.backbone, "resnet18");
  EXPECT_EQ(ok.input.width, 480);
  EXPECT_EQ(ok.input.height, 320);
  EXPECT_EQ(ok.numrho, 64);
  EXPECT_DOUBLE_EQ(ok.lr, 2e-4);  // the reference's Adam rate by default
}

}  // namespace
}  // namespace agronav

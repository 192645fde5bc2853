#include "agronav/tools/fused_training.hpp"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/synth.hpp"
#include "core/random.hpp"
#include "models/fused/fused_model_file.hpp"
#include "test_support.hpp"
#include "tools/train/fused_augment.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A few synthetic fields: classes, rows and lane boundaries at once.
std::string SynthFields(const std::string& dir, int count) {
  SynthOptions o;
  o.output_dir = dir;
  o.count = count;
  o.size = {160, 96};
  o.seed = 3;
  o.show_progress = false;
  WriteSynthDataset(o);
  return dir;
}

FusedTrainConfig TinyConfig(const std::string& synth, const std::string& out, int iterations) {
  FusedTrainConfig c;
  c.numangle = 16;
  c.numrho = 20;
  c.input = {64, 64};
  c.sources = {{"synth:" + synth, 1.0, ""}, {"perspective-veg:" + test::SharedData("perspective-veg"), 0.5, ""}};
  c.validation_lines = {"synth:" + synth + ":val"};
  c.validation_seg = {"perspective-veg:" + test::SharedData("perspective-veg")};
  c.iterations = iterations;
  c.batch_size = 2;
  c.warmup = 1;
  c.checkpoint_every = 2;
  c.validate_every = 1000;
  c.output_dir = out;
  return c;
}

TEST(TrainFused, ResumingEqualsTrainingWithoutInterruption) {
  const std::string dir = test::ScratchDir();
  const std::string synth = SynthFields(dir + "/synth", 12);
  TrainRun quiet;
  quiet.show_progress = false;
  TrainFused(TinyConfig(synth, dir + "/straight", 4), quiet);
  TrainRun first = quiet;
  first.stop_after = 2;
  EXPECT_EQ(TrainFused(TinyConfig(synth, dir + "/resumed", 4), first).iterations, 2);
  TrainRun second = quiet;
  second.resume = true;
  EXPECT_EQ(TrainFused(TinyConfig(synth, dir + "/resumed", 4), second).iterations, 4);

  const FusedModelFile a = LoadFusedModel(dir + "/straight/last.agronav");
  const FusedModelFile b = LoadFusedModel(dir + "/resumed/last.agronav");
  for (const auto& p : a.network->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), b.network->named_parameters()[p.key()])) << p.key();
  for (const auto& buffer : a.network->named_buffers())
    EXPECT_TRUE(torch::equal(buffer.value(), b.network->named_buffers()[buffer.key()])) << buffer.key();
  // Every validation set has its row in validation.csv.
  std::ifstream csv(dir + "/straight/validation.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("synth:" + synth + ":val"));
  EXPECT_THAT(text, HasSubstr("perspective-veg:"));
}

// A run bounded by time stops after the iteration that used it up (here
// the first), keeps a checkpoint, and resumes to the end.
TEST(TrainFused, ARunBoundedByTimeStopsAndResumes) {
  const std::string dir = test::ScratchDir();
  const std::string synth = SynthFields(dir + "/synth", 12);
  TrainRun quick;
  quick.show_progress = false;
  quick.stop_after_seconds = 1e-9;
  EXPECT_EQ(TrainFused(TinyConfig(synth, dir + "/timed", 3), quick).iterations, 1);
  EXPECT_TRUE(fs::exists(dir + "/timed/checkpoint.pt"));
  TrainRun rest;
  rest.show_progress = false;
  rest.resume = true;
  EXPECT_EQ(TrainFused(TinyConfig(synth, dir + "/timed", 3), rest).iterations, 3);
}

// Ctrl-C (the interrupt flag) ends the run after the iteration in
// progress, with its checkpoint, and says so; a resume goes on to the end.
TEST(TrainFused, AnInterruptedRunKeepsItsCheckpointAndResumes) {
  const std::string dir = test::ScratchDir();
  const std::string synth = SynthFields(dir + "/synth", 12);
  const std::atomic<bool> asked{true};
  TrainRun interrupted;
  interrupted.show_progress = false;
  interrupted.interrupt = &asked;
  const TrainSummary first = TrainFused(TinyConfig(synth, dir + "/run", 3), interrupted);
  EXPECT_TRUE(first.interrupted);
  EXPECT_EQ(first.iterations, 1);
  EXPECT_TRUE(fs::exists(dir + "/run/checkpoint.pt"));
  TrainRun rest;
  rest.show_progress = false;
  rest.resume = true;
  const TrainSummary second = TrainFused(TinyConfig(synth, dir + "/run", 3), rest);
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.iterations, 3);
}

TEST(TrainFused, SemanticLineSetsAreRefusedWithTheReason) {
  const std::string dir = test::ScratchDir();
  FusedTrainConfig c = TinyConfig(SynthFields(dir + "/synth", 4), dir + "/out", 2);
  c.sources.push_back({"sel:" + test::SharedData("sel-train") + ":val", 1.0, ""});
  TrainRun quiet;
  quiet.show_progress = false;
  try {
    TrainFused(c, quiet);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("semantic line sets"));
  }
}

// A drawn line must stay on the line the augmentation reports, through
// every crop, resize and flip: the labels would teach wrong lines otherwise.
TEST(FusedAugment, LinesFollowTheCropResizeAndFlip) {
  FusedTrainConfig c;
  c.input = {96, 96};
  c.crop_probability = 1.0;
  c.crop_min_scale = 0.5;
  c.low_resolution_probability = c.blur_probability = c.jpeg_probability = 0;
  c.photometric = false;
  FusedSample s;
  s.image = cv::Mat(120, 200, CV_8UC3, cv::Scalar(0, 0, 0));
  const Line drawn{{40, 0}, {150, 119}};
  cv::line(s.image, cv::Point(40, 0), cv::Point(150, 119), cv::Scalar(255, 255, 255), 3);
  s.has_lines = {true, false};
  s.lines = {{drawn}, {}};
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Random random(seed);
    const AugmentedSample a = Augment(s, c, random);
    ASSERT_EQ(a.rgb.rows, 96);
    ASSERT_EQ(a.labels.rows, 96);
    EXPECT_EQ(a.labels.at<std::uint8_t>(10, 10), kIgnoreLabel);  // no labels: all ignored
    cv::Mat gray;
    cv::cvtColor(a.rgb, gray, cv::COLOR_RGB2GRAY);
    if (a.lines[0].empty()) {
      EXPECT_EQ(cv::countNonZero(gray > 128), 0) << "seed " << seed << ": the line was cropped away but is visible";
      continue;
    }
    ASSERT_EQ(a.lines[0].size(), 1u);
    const Line& l = a.lines[0][0];
    // Every bright pixel lies near the reported line: the drawn line's half
    // width (1.5 px) times the largest enlargement of a crop (96 / (120 * 0.5
    // / sqrt(1.25)) = 1.79), plus a pixel of rounding: 3.7 px. A wrong shift,
    // scale or flip puts them tens of pixels away.
    const double dx = l.p2.x - l.p1.x, dy = l.p2.y - l.p1.y, length = std::hypot(dx, dy);
    for (int y = 0; y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x)
        if (gray.at<std::uint8_t>(y, x) > 200) {
          const double distance = std::abs(dy * (x - l.p1.x) - dx * (y - l.p1.y)) / length;
          ASSERT_LT(distance, 3.7) << "seed " << seed << " pixel " << x << "," << y;
        }
    ++checked;
  }
  EXPECT_GT(checked, 15);
}

TEST(FusedTrainConfig, BadConfigsNameTheField) {
  const std::string dir = test::ScratchDir();
  auto expect = [&](const std::string& yaml, const std::string& field) {
    const std::string path = dir + "/c.yaml";
    std::ofstream(path) << yaml;
    try {
      LoadFusedTrainConfig(path);
      ADD_FAILURE() << yaml;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(field)) << yaml;
      EXPECT_THAT(e.what(), HasSubstr(path));
    }
  };
  const std::string ok = "sources: [{dataset: 'crdld:x'}]\nvalidation: {lines: ['crdld:x:val']}\n";
  expect(ok + "input_size: [100, 64]\n", "input_size");
  expect(ok + "default_line_kind: semantic\n", "default_line_kind");
  expect(ok + "augment: {blur_probability: 2}\n", "augment.blur_probability");
  expect(ok + "augment: {rotate: 1}\n", "rotate");
  expect("sources: [{dataset: 'crdld:x'}]\n", "validation");
  expect(ok + "optimizer: {lr: -1}\n", "lr");
  expect(ok + "weight_average: 1\n", "weight_average");
  expect(ok + "class_weights: {person: 2}\n", "class_weights.person");
  expect(ok + "class_weights: {human: 0}\n", "class_weights.human");
  std::ofstream(dir + "/good.yaml") << ok << "iterations: 7\naugment: {flip: false}\nweight_average: 0\ninit_from: m.agronav\n"
                                    << "class_weights: {human: 3, vehicle: 2}\n";
  const FusedTrainConfig c = LoadFusedTrainConfig(dir + "/good.yaml");
  EXPECT_EQ(c.iterations, 7);
  EXPECT_EQ(c.class_weights.at("human"), 3);
  EXPECT_EQ(c.class_weights.at("vehicle"), 2);
  EXPECT_EQ(c.weight_average, 0);
  EXPECT_EQ(c.init_from, "m.agronav");
  EXPECT_FALSE(c.flip);
  EXPECT_EQ(c.sources.at(0).dataset, "crdld:x");
}

// The last logged training loss of a run.
double LastLoss(const std::string& out) {
  std::ifstream csv(out + "/train_log.csv");
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  const size_t a = last.find(',', last.find(',') + 1);  // iteration,stage,loss,...
  return std::stod(last.substr(a + 1));
}

// CRDLD has rows but no masks: with pseudo-labels its samples add the class
// cross-entropy (about ln 8 at the start) to the Hough loss.
TEST(TrainFused, ExcessGreenPseudoLabelsGiveARowSetClasses) {
  const std::string dir = test::ScratchDir();
  FusedTrainConfig c = TinyConfig(SynthFields(dir + "/synth", 12), dir + "/rows-only", 2);
  c.sources = {{"crdld:" + test::SharedData("crdld-train") + ":val", 1.0, ""}};
  TrainRun quiet;
  quiet.show_progress = false;
  EXPECT_EQ(TrainFused(c, quiet).iterations, 2);
  c.sources[0].pseudo_labels = "excess-green";
  c.output_dir = dir + "/with-classes";
  EXPECT_EQ(TrainFused(c, quiet).iterations, 2);
  EXPECT_GT(LastLoss(dir + "/with-classes") - LastLoss(dir + "/rows-only"), 1.0);
  c.sources[0].pseudo_labels = "teacher";
  try {
    c.Validate();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("pseudo_labels"));
  }
}

// A pseudo-labelled set (agronav pseudo-label --rows) supervises its rows
// and the classes its teacher was sure of; 255 adds nothing.
TEST(TrainFused, PseudoLabelledRowsTrainWithTheClassesTheTeacherWasSureOf) {
  const std::string dir = test::ScratchDir();
  auto write_set = [&](const std::string& name, int label) {
    const std::string set = dir + "/" + name;
    for (const char* sub : {"images", "rows", "labels", "splits"}) fs::create_directories(set + "/" + sub);
    std::string split;
    for (int i = 0; i < 3; ++i) {
      const std::string id = "f" + std::to_string(i);
      cv::Mat image(64, 96, CV_8UC3, cv::Scalar(40, 90 + 20 * i, 60));
      cv::line(image, {30, 63}, {48, 0}, cv::Scalar(30, 200, 40), 4);
      cv::imwrite(set + "/images/" + id + ".jpg", image);
      std::ofstream(set + "/rows/" + id + ".txt") << NklLinesText({{{30, 63}, {48, 0}}});
      cv::imwrite(set + "/labels/" + id + ".png", cv::Mat(64, 96, CV_8UC1, cv::Scalar(label)));
      split += id + "\n";
    }
    std::ofstream(set + "/splits/train.txt") << split;
    return "pseudo-rows:" + set + ":train";
  };
  FusedTrainConfig c = TinyConfig(SynthFields(dir + "/synth", 12), dir + "/unsure", 2);
  c.sources = {{write_set("unsure", 255), 1.0, ""}};
  TrainRun quiet;
  quiet.show_progress = false;
  EXPECT_EQ(TrainFused(c, quiet).iterations, 2);
  c.sources = {{write_set("sure", adaptation::kSoil), 1.0, ""}};
  c.output_dir = dir + "/sure";
  EXPECT_EQ(TrainFused(c, quiet).iterations, 2);
  EXPECT_GT(LastLoss(dir + "/sure") - LastLoss(dir + "/unsure"), 1.0);

  // Unsure rows (the lattice's beyond the seen ones): their bins add
  // nothing, so the same batches weigh less (by a few per cent: the loss is
  // mostly the true row's bins').
  const std::string beyond = write_set("beyond", 255);
  for (int i = 0; i < 3; ++i) {
    fs::create_directories(dir + "/beyond/unsure");
    std::ofstream(dir + "/beyond/unsure/f" + std::to_string(i) + ".txt")
        << NklLinesText({{{0, 40}, {20, 0}}, {{70, 63}, {95, 20}}, {{80, 63}, {95, 45}}});
  }
  c.sources = {{beyond, 1.0, ""}};
  c.output_dir = dir + "/beyond-run";
  EXPECT_EQ(TrainFused(c, quiet).iterations, 2);
  EXPECT_LT(LastLoss(dir + "/beyond-run"), 0.99 * LastLoss(dir + "/unsure"));
}

// With a vanishing learning rate a further stage keeps the weights it
// starts from; from scratch it would not.
TEST(TrainFused, InitFromStartsWhereTheEarlierModelEnded) {
  const std::string dir = test::ScratchDir();
  const std::string synth = SynthFields(dir + "/synth", 12);
  TrainRun quiet;
  quiet.show_progress = false;
  TrainFused(TinyConfig(synth, dir + "/first", 2), quiet);
  FusedTrainConfig c = TinyConfig(synth, dir + "/again", 1);
  c.lr = 1e-12;
  c.min_lr = 0;
  c.weight_average = 0;
  c.seed = 99;  // another initialization, were it used
  TrainFused(c, quiet);
  c.init_from = dir + "/first/last.agronav";
  c.output_dir = dir + "/continued";
  TrainFused(c, quiet);

  const FusedModelFile first = LoadFusedModel(dir + "/first/last.agronav");
  const FusedModelFile again = LoadFusedModel(dir + "/again/last.agronav");
  const FusedModelFile continued = LoadFusedModel(dir + "/continued/last.agronav");
  int differ_from_scratch = 0;
  for (const auto& p : first.network->named_parameters()) {
    EXPECT_TRUE(torch::allclose(p.value(), continued.network->named_parameters()[p.key()], 1e-3, 1e-6)) << p.key();
    if (!torch::allclose(p.value(), again.network->named_parameters()[p.key()], 1e-3, 1e-6)) ++differ_from_scratch;
  }
  EXPECT_GT(differ_from_scratch, 10);

  c.architecture = "fused-mobilenetv3-small-os16";  // the same weights at output stride 16
  c.output_dir = dir + "/os16";
  TrainFused(c, quiet);
  const FusedModelFile os16 = LoadFusedModel(dir + "/os16/last.agronav");
  EXPECT_EQ(os16.info.architecture, "fused-mobilenetv3-small-os16");
  for (const auto& p : first.network->named_parameters())
    EXPECT_TRUE(torch::allclose(p.value(), os16.network->named_parameters()[p.key()], 1e-3, 1e-6)) << p.key();
  c.architecture = "fused-mobilenetv3-small-os16-hough-context";  // more layers, which start as the identity
  c.output_dir = dir + "/hough-context";
  TrainFused(c, quiet);
  const FusedModelFile context = LoadFusedModel(dir + "/hough-context/last.agronav");
  for (const auto& p : first.network->named_parameters())
    EXPECT_TRUE(torch::allclose(p.value(), context.network->named_parameters()[p.key()], 1e-3, 1e-6)) << p.key();
  EXPECT_GT(context.network->parameters().size(), first.network->parameters().size());
  c.init_from = dir + "/hough-context/last.agronav";  // and back is refused: the blocks would be lost
  c.architecture = "fused-mobilenetv3-small-os16";
  c.output_dir = dir + "/without-context";
  EXPECT_THROW(TrainFused(c, quiet), ConfigError);
  c.init_from = dir + "/first/last.agronav";
  c.architecture = "fused-mobilenetv3-large";  // other weights
  c.output_dir = dir + "/large";
  EXPECT_THROW(TrainFused(c, quiet), ConfigError);
  c.architecture = "fused-mobilenetv3-small";

  c.numangle = 24;  // another Hough space than the start's
  c.output_dir = dir + "/mismatch";
  try {
    TrainFused(c, quiet);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("init_from"));
    EXPECT_THAT(e.what(), HasSubstr("16x20"));
  }
}

TEST(FusedTrainConfig, LeavingOutASetDropsItsSourcesAndKeepsItsValidation) {
  FusedTrainConfig c;
  c.sources = {{"crdld:a:train", 2.0, "excess-green"}, {"cwfid:b:train", 0.5, ""}, {"synth:c:train", 1.0, ""},
               {"cwfid:d", 0.25, ""}};
  c.validation_seg = {"cwfid:b:test"};
  c.LeaveOut({"cwfid"});
  ASSERT_EQ(c.sources.size(), 2u);
  EXPECT_EQ(c.sources[0].dataset, "crdld:a:train");
  EXPECT_EQ(c.sources[1].dataset, "synth:c:train");
  EXPECT_EQ(c.validation_seg, std::vector<std::string>{"cwfid:b:test"});
  c.LeaveOut({});
  EXPECT_EQ(c.sources.size(), 2u);
  EXPECT_THROW(
      {
        try {
          c.LeaveOut({"peanut"});
        } catch (const ConfigError& e) {
          EXPECT_THAT(e.what(), HasSubstr("no training source is a peanut set"));
          throw;
        }
      },
      ConfigError);
  EXPECT_THROW(
      {
        try {
          c.LeaveOut({"crdld", "synth"});
        } catch (const ConfigError& e) {
          EXPECT_THAT(e.what(), HasSubstr("no training source would remain"));
          throw;
        }
      },
      ConfigError);
}

TEST(FusedTrainConfig, TheShippedRecipeLoads) {
  const FusedTrainConfig c =
      LoadFusedTrainConfig(std::string(AGRONAV_SOURCE_DIR) + "/configs/train_fused_mobilenetv3_small.yaml");
  EXPECT_EQ(c.architecture, "fused-mobilenetv3-small");
  EXPECT_FALSE(c.validation_lines.empty());
}

}  // namespace
}  // namespace agronav

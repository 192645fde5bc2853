#include "agronav/tools/evaluation.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "agronav/error.hpp"
#include "agronav/results.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using test::Occurrences;
using test::ReadText;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A tiny NKL set: two 200x100 images with two lines each.
std::string MakeNklSet(const std::string& root) {
  fs::create_directories(root);
  cv::imwrite(root + "/a.jpg", cv::Mat(100, 200, CV_8UC3, cv::Scalar(50, 80, 110)));
  cv::imwrite(root + "/b.jpg", cv::Mat(100, 200, CV_8UC3, cv::Scalar(50, 80, 110)));
  std::ofstream(root + "/a.txt") << "2 40 0 20 99 160 0 180 99\n";
  std::ofstream(root + "/b.txt") << "2 90 0 50 99 110 0 150 99\n";
  return root;
}

std::string Record(const std::string& source, const std::vector<std::array<double, 4>>& lines, bool lane) {
  nlohmann::json j = {{"source", source}, {"frame", 0}, {"status", lane ? "ok" : "no_lane"}};
  j["lines"] = nlohmann::json::array();
  for (const auto& l : lines) j["lines"].push_back({{"x1", l[0]}, {"y1", l[1]}, {"x2", l[2]}, {"y2", l[3]}, {"score", 1}});
  j["steering"] = lane ? nlohmann::json{{"offset_px", 0.0}, {"offset", 0.0}, {"heading_deg", 0.0}} : nlohmann::json();
  return j.dump() + "\n";
}

TEST(EvaluateLines, PerfectPredictionsScoreOneAndFilesAreWritten) {
  const std::string dir = test::ScratchDir();
  const auto data = OpenLineDataset({"nkl", MakeNklSet(dir + "/set"), ""});
  std::ofstream(dir + "/pred.jsonl") << Record("elsewhere/a.jpg", {{40, 0, 20, 99}, {160, 0, 180, 99}}, true)
                                     << Record(dir + "/set/b.jpg", {{90, 0, 50, 99}}, false);
  const auto predictor = JsonlLinePredictor(dir + "/pred.jsonl");
  EvalOutput output;
  output.output_dir = dir + "/out";
  output.show_progress = false;
  const LineEvalReport r = EvaluateLines(*data, *predictor, {}, output);
  EXPECT_EQ(r.images, 2);
  EXPECT_EQ(r.true_lines, 4);
  EXPECT_EQ(r.predicted_lines, 3);
  // Every prediction is exact: P = 1 at every threshold, R = 3/4.
  EXPECT_NEAR(r.metrics.mean_precision, 1.0, 1e-12);
  EXPECT_NEAR(r.metrics.mean_recall, 0.75, 1e-12);
  EXPECT_NEAR(r.metrics.f_at_95, 2 * 0.75 / (1.75 + 1e-6), 1e-9);
  EXPECT_TRUE(fs::exists(dir + "/out/metrics.json"));
  EXPECT_TRUE(fs::exists(dir + "/out/per_image.csv"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir + "/out/worst"), fs::directory_iterator{}), 2);
  const std::string report = ReadText(dir + "/out/report.html");
  EXPECT_THAT(report, HasSubstr("<th>Avg. precision</th><td>1.0000</td>"));
  EXPECT_THAT(report, HasSubstr("<th>Avg. recall</th><td>0.7500</td>"));
  EXPECT_THAT(report, HasSubstr("Precision, recall and F by EA-score threshold"));
  EXPECT_EQ(Occurrences(report, "data:image/jpeg;base64,"), 2);  // the worst images
}

TEST(EvaluateCenterline, ErrorsAgainstTheLaneOfTheTrueLines) {
  const std::string dir = test::ScratchDir();
  const auto data = OpenLineDataset({"nkl", MakeNklSet(dir + "/set"), ""});
  // Image a: true lane centre at the bottom (20 + 180) / 2 = 100 = W / 2; predicted
  // offset 0 -> error 0. Image b: true centre (50 + 150) / 2 = 100 too; the
  // prediction has no lane -> counted, not scored.
  std::ofstream(dir + "/pred.jsonl") << Record("a.jpg", {}, true) << Record("b.jpg", {}, false);
  const auto predictor = JsonlLinePredictor(dir + "/pred.jsonl");
  EvalOutput output;
  output.output_dir = dir + "/out";
  output.show_progress = false;
  const CenterlineEvalReport r = EvaluateCenterline(*data, *predictor, {}, output);
  EXPECT_EQ(r.images, 2);
  EXPECT_EQ(r.true_lanes, 2);
  EXPECT_EQ(r.predicted_lanes, 1);
  EXPECT_EQ(r.both, 1);
  EXPECT_NEAR(r.offset_px.median, 0.0, 1e-9);
  // True heading of a: centre x(y) = 100 at the bottom, 100 at the top too: 0.
  EXPECT_NEAR(r.heading_deg.median, 0.0, 1e-9);
  const std::string report = ReadText(dir + "/out/report.html");
  EXPECT_THAT(report, HasSubstr("<th>lanes</th><td>2 true, 1 predicted, 1 both</td>"));
  EXPECT_THAT(report, HasSubstr("lane missed"));  // b, the worst
}

TEST(EvaluateSegmentation, PredictionsDirectoryAgainstLabels) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/set/images");
  fs::create_directories(dir + "/set/labels");
  fs::create_directories(dir + "/pred");
  cv::imwrite(dir + "/set/images/x.png", cv::Mat(10, 10, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::Mat truth(10, 10, CV_8UC1, cv::Scalar(agroscapes::kSoil));
  truth.colRange(0, 5).setTo(agroscapes::kCrop);
  cv::imwrite(dir + "/set/labels/x.png", truth);
  cv::Mat guess(10, 10, CV_8UC1, cv::Scalar(adaptation::kSoil));
  guess.colRange(0, 4).setTo(adaptation::kVegetation);  // one column short
  cv::imwrite(dir + "/pred/x.png", guess);
  const auto data = OpenSegDataset({"agroscapes", dir + "/set", ""});
  const auto predictor = DirectorySegPredictor(dir + "/pred", ClassSet::kAdaptation);
  EvalOutput output;
  output.output_dir = dir + "/out";
  output.show_progress = false;
  const SegEvalReport r = EvaluateSegmentation(*data, *predictor, SegSpace::kVegetation, output);
  ASSERT_EQ(r.iou.size(), 2u);
  EXPECT_NEAR(r.iou[1], 40.0 / 50, 1e-12);  // vegetation
  EXPECT_NEAR(r.iou[0], 50.0 / 60, 1e-12);  // the rest
  EXPECT_NEAR(r.pixel_accuracy, 0.9, 1e-12);
  // The confusion matrix: of 50 vegetation pixels, 40 seen as vegetation and 10 not.
  const std::string report = ReadText(dir + "/out/report.html");
  EXPECT_THAT(report, HasSubstr("<title>vegetation as not vegetation: 10</title>"));
  EXPECT_THAT(report, HasSubstr("<title>vegetation as vegetation: 40</title>"));
  EXPECT_THAT(report, HasSubstr(">80%<"));
  EXPECT_THAT(report, HasSubstr("<th>mean IoU</th><td>0.8167</td>"));
  const SegEvalReport a = EvaluateSegmentation(*data, *predictor, SegSpace::kAdaptation, output);
  EXPECT_EQ(a.class_names.size(), 8u);
  EXPECT_TRUE(std::isnan(a.iou[adaptation::kSky]));
  EXPECT_NEAR(a.mean_iou, (40.0 / 50 + 50.0 / 60) / 2, 1e-12);
}

TEST(ReadResultRecords, MalformedLinesNameTheFileAndLine) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/r.jsonl") << Record("a.jpg", {{1, 2, 3, 4}}, true) << "{\"source\": \"b.jpg\"}\n";
  try {
    ReadResultRecords(dir + "/r.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("r.jsonl:2"));
  }
  std::ofstream(dir + "/ok.jsonl") << Record("a.jpg", {{1, 2, 3, 4}}, true);
  const auto records = ReadResultRecords(dir + "/ok.jsonl");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].lines.size(), 1u);
  EXPECT_TRUE(records[0].steering.has_value());
  EXPECT_THROW(JsonlLinePredictor(dir + "/missing.jsonl"), InputError);
}

}  // namespace
}  // namespace agronav

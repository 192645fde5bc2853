#include "agronav/runner.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "agronav/error.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

// The runner's mechanics, on the fastest pipeline.
Pipeline ClassicalPipeline() {
  PipelineOptions options;
  options.method = Method::kClassical;
  return Pipeline(options);
}
namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<nlohmann::json> ReadRecords(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> records;
  for (std::string line; std::getline(in, line);) records.push_back(nlohmann::json::parse(line));
  return records;
}

bool AnyPartialFile(const std::string& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.path().string().find(".partial") != std::string::npos) return true;
  return false;
}

TEST(RunPipeline, DirectoryWithABadImageWritesEveryRecord) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/in");
  cv::imwrite(dir + "/in/a.png", RenderFieldScene(FieldScene{}).image);
  std::ofstream(dir + "/in/b.jpg") << "broken";
  cv::imwrite(dir + "/in/c.png", cv::Mat(90, 160, CV_8UC3, cv::Scalar(60, 90, 120)));  // bare soil: no lane

  RunOptions options;
  options.output_dir = dir + "/out";
  options.show_progress = false;
  const RunSummary summary = RunPipeline(dir + "/in", ClassicalPipeline(), options);
  EXPECT_EQ(summary.frames, 3);
  EXPECT_EQ(summary.ok, 1);
  EXPECT_EQ(summary.no_lane, 1);
  EXPECT_EQ(summary.errors, 1);
  ASSERT_EQ(summary.error_messages.size(), 1u);
  EXPECT_THAT(summary.error_messages[0], HasSubstr("b.jpg"));

  const auto records = ReadRecords(dir + "/out/results.jsonl");
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0]["status"], "ok");
  EXPECT_EQ(records[0]["width"], 640);
  EXPECT_EQ(records[0]["lane"]["left"].size(), 4u);
  EXPECT_EQ(records[0]["steering"].size(), 3u);
  EXPECT_EQ(records[1]["status"], "error");
  EXPECT_THAT(records[1]["reason"].get<std::string>(), HasSubstr("b.jpg"));
  EXPECT_EQ(records[2]["status"], "no_lane");
  EXPECT_TRUE(records[2]["lane"].is_null());
  EXPECT_TRUE(records[2]["reason"].is_string());
  for (const auto& r : records)
    for (const char* key : {"source", "frame", "width", "height", "status", "reason", "line_kind", "lines", "lane",
                            "centerline", "steering", "timing_ms"})
      EXPECT_TRUE(r.contains(key)) << key;

  EXPECT_TRUE(fs::exists(dir + "/out/annotated/a.jpg"));
  EXPECT_TRUE(fs::exists(dir + "/out/annotated/c.jpg"));
  EXPECT_TRUE(fs::exists(dir + "/out/summary.json"));
  EXPECT_FALSE(AnyPartialFile(dir + "/out"));
}

TEST(RunPipeline, VideoGivesAnAnnotatedVideoAndStopsAtMaxFrames) {
  const std::string dir = test::ScratchDir();
  const std::string video = dir + "/clip.avi";
  cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(320, 180));
  FieldScene scene;
  scene.size = {320, 180};
  for (int i = 0; i < 5; ++i) {
    scene.camera.forward_m = 0.1 * i;
    writer.write(RenderFieldScene(scene).image);
  }
  writer.release();

  RunOptions options;
  options.output_dir = dir + "/out";
  options.show_progress = false;
  options.max_frames = 4;
  const RunSummary summary = RunPipeline(video, ClassicalPipeline(), options);
  EXPECT_EQ(summary.frames, 4);
  EXPECT_EQ(summary.ok, 4);
  EXPECT_EQ(ReadRecords(summary.results_path).size(), 4u);
  ASSERT_EQ(summary.annotated_path, dir + "/out/annotated.mp4");
  cv::VideoCapture annotated(summary.annotated_path);
  ASSERT_TRUE(annotated.isOpened());
  EXPECT_EQ(static_cast<int>(annotated.get(cv::CAP_PROP_FRAME_COUNT)), 4);
  EXPECT_FALSE(AnyPartialFile(dir + "/out"));
}

TEST(RunPipeline, UnwritableOutputFailsBeforeReading) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/file") << "x";
  RunOptions options;
  options.output_dir = dir + "/file/out";
  options.show_progress = false;
  EXPECT_THROW(RunPipeline(dir, ClassicalPipeline(), options), OutputError);
}

}  // namespace
}  // namespace agronav

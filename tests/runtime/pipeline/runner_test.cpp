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
Navigator ClassicalNavigator(Tracking tracking = Tracking::kAuto) {
  NavigatorOptions options;
  options.pipeline.method = Method::kClassical;
  options.tracking = tracking;
  return Navigator(options);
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

TEST(RunNavigator, DirectoryWithABadImageWritesEveryRecord) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/in");
  cv::imwrite(dir + "/in/a.png", RenderFieldScene(FieldScene{}).image);
  std::ofstream(dir + "/in/b.jpg") << "broken";
  cv::imwrite(dir + "/in/c.png", cv::Mat(90, 160, CV_8UC3, cv::Scalar(60, 90, 120)));  // bare soil: no lane

  RunOptions options;
  options.output_dir = dir + "/out";
  options.show_progress = false;
  Navigator navigator = ClassicalNavigator();
  const RunSummary summary = RunNavigator(dir + "/in", navigator, options);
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
  EXPECT_EQ(records[0]["tracked"]["state"], "tracking");  // stills (tracking auto): each image on its own
  EXPECT_EQ(records[0]["tracked"]["steering"], records[0]["steering"]);
  EXPECT_EQ(records[2]["tracked"]["state"], "searching");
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

TEST(RunNavigator, VideoGivesAnAnnotatedVideoAndStopsAtMaxFrames) {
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
  Navigator navigator = ClassicalNavigator();
  const RunSummary summary = RunNavigator(video, navigator, options);
  EXPECT_EQ(summary.frames, 4);
  EXPECT_EQ(summary.ok, 4);
  const auto records = ReadRecords(summary.results_path);
  ASSERT_EQ(records.size(), 4u);
  // A video is tracked: timestamps from its 10 fps, the tracked steering beside the frame's own.
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_NEAR(records[i]["timestamp_s"].get<double>(), 0.1 * i, 1e-6);
    EXPECT_EQ(records[i]["tracked"]["state"], "tracking") << i;
    EXPECT_FALSE(records[i]["tracked"]["steering"].is_null()) << i;
  }
  // The first frame starts the track at its own measurement.
  EXPECT_NEAR(records[0]["tracked"]["steering"]["offset"].get<double>(), records[0]["steering"]["offset"].get<double>(),
              1e-6);
  ASSERT_EQ(summary.annotated_path, dir + "/out/annotated.mp4");
  cv::VideoCapture annotated(summary.annotated_path);
  ASSERT_TRUE(annotated.isOpened());
  EXPECT_EQ(static_cast<int>(annotated.get(cv::CAP_PROP_FRAME_COUNT)), 4);
  EXPECT_FALSE(AnyPartialFile(dir + "/out"));
}

TEST(RunNavigator, UnwritableOutputFailsBeforeReading) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/file") << "x";
  RunOptions options;
  options.output_dir = dir + "/file/out";
  options.show_progress = false;
  Navigator navigator = ClassicalNavigator();
  EXPECT_THROW(RunNavigator(dir, navigator, options), OutputError);
}

}  // namespace
}  // namespace agronav

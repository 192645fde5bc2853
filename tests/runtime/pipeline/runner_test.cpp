#include "agronav/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "agronav/error.hpp"
#include "agronav/video_writer.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using test::Occurrences;
using test::ReadText;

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
  EXPECT_FALSE(summary.steadiness.has_value());  // stills: no drive over time

  const auto records = ReadRecords(dir + "/out/results.jsonl");
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0]["status"], "ok");
  EXPECT_EQ(records[0]["width"], 640);
  EXPECT_EQ(records[0]["lane"]["left"].size(), 4u);
  EXPECT_EQ(records[0]["steering"].size(), 3u);
  EXPECT_EQ(records[1]["status"], "error");
  EXPECT_THAT(records[1]["reason"].get<std::string>(), HasSubstr("b.jpg"));
  EXPECT_EQ(records[0]["tracking"]["state"], "tracking");  // stills (tracking auto): each image on its own
  EXPECT_EQ(records[0]["state"], "follow");
  EXPECT_TRUE(records[0]["stop_reason"].is_null());
  for (const char* key : {"offset_px", "offset", "heading_deg"})
    EXPECT_EQ(records[0]["tracking"][key], records[0]["steering"][key]) << key;
  EXPECT_EQ(records[2]["tracking"]["state"], "searching");
  EXPECT_EQ(records[2]["state"], "stop");
  EXPECT_EQ(records[2]["stop_reason"], "lane lost");
  EXPECT_EQ(records[2]["tracking"]["confidence"], 0.0);
  EXPECT_TRUE(records[2]["ground"].is_null());  // no calibrated camera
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

// A repeated input is read again from its start, its frames numbered and
// timed on (the track sees one clock); an open source cannot be read again.
TEST(RunNavigator, ARepeatedInputNumbersAndTimesItsFramesOn) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/in");
  FieldScene scene;
  scene.size = {320, 180};
  for (int i = 0; i < 3; ++i) {
    scene.camera.forward_m = 0.1 * i;
    cv::imwrite(dir + "/in/" + std::to_string(i) + ".png", RenderFieldScene(scene).image);
  }
  RunOptions options;
  options.output_dir = dir + "/out";
  options.show_progress = false;
  options.write_annotated = false;
  options.repeat = 4;
  Navigator navigator = ClassicalNavigator(Tracking::kOn);
  const RunSummary summary = RunNavigator(dir + "/in", navigator, options);
  EXPECT_EQ(summary.frames, 12);
  EXPECT_EQ(summary.ok, 12);
  const auto records = ReadRecords(summary.results_path);
  ASSERT_EQ(records.size(), 12u);
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i]["frame"], i);
    EXPECT_NEAR(records[i]["t"].get<double>(), 0.1 * i, 1e-9);  // files_fps 10
    EXPECT_THAT(records[i]["source"].get<std::string>(), HasSubstr(std::to_string(i % 3) + ".png"));
  }
  options.repeat = 0;
  EXPECT_THROW(RunNavigator(dir + "/in", navigator, options), ConfigError);
  options.repeat = 2;
  EXPECT_THROW(RunNavigator(OpenFrameSource(dir + "/in"), "in", navigator, options), ConfigError);
}

// What a run keeps does not grow with its length: the first 100 error
// messages (all the errors counted).
TEST(RunNavigator, KeepsTheFirstErrorMessagesAndCountsThemAll) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/in");
  for (size_t i = 0; i < kMaxErrorMessages + 5; ++i) std::ofstream(dir + "/in/" + std::to_string(i) + ".jpg") << "x";
  RunOptions options;
  options.output_dir = dir + "/out";
  options.show_progress = false;
  Navigator navigator = ClassicalNavigator();
  const RunSummary summary = RunNavigator(dir + "/in", navigator, options);
  EXPECT_EQ(summary.errors, static_cast<long long>(kMaxErrorMessages + 5));
  ASSERT_EQ(summary.error_messages.size(), kMaxErrorMessages);
  EXPECT_THAT(summary.error_messages.front(), HasSubstr("0.jpg"));
  EXPECT_EQ(ReadRecords(summary.results_path).size(), kMaxErrorMessages + 5);  // every record written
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
    EXPECT_NEAR(records[i]["t"].get<double>(), 0.1 * i, 1e-6);
    EXPECT_EQ(records[i]["tracking"]["state"], "tracking") << i;
    EXPECT_EQ(records[i]["state"], "follow") << i;
    EXPECT_TRUE(records[i]["tracking"]["offset"].is_number()) << i;
    EXPECT_EQ(records[i]["tracking"]["confidence"], 1.0) << i;
  }
  // The first frame starts the track at its own measurement.
  EXPECT_NEAR(records[0]["tracking"]["offset"].get<double>(), records[0]["steering"]["offset"].get<double>(), 1e-6);
  ASSERT_EQ(summary.annotated_path, dir + "/out/annotated.avi");
  cv::VideoCapture annotated(summary.annotated_path);
  ASSERT_TRUE(annotated.isOpened());
  EXPECT_EQ(static_cast<int>(annotated.get(cv::CAP_PROP_FRAME_COUNT)), 4);
  // The report: offset, heading, state, confidence and time over the run, and the first frame.
  ASSERT_EQ(summary.report_path, dir + "/out/report.html");
  const std::string report = ReadText(summary.report_path);
  EXPECT_EQ(Occurrences(report, "<figure>"), 6);
  EXPECT_EQ(Occurrences(report, "data:image/jpeg;base64,"), 1);
  EXPECT_THAT(report, HasSubstr("<figcaption>Drive state</figcaption>"));
  EXPECT_THAT(report, HasSubstr("<th>lane found</th><td>4 (100.0%)</td>"));
  EXPECT_THAT(report, HasSubstr("<th>drive states</th><td>follow 4 (100.0%), coast 0 (0.0%), stop 0 (0.0%); 0 changes"));
  EXPECT_FALSE(AnyPartialFile(dir + "/out"));
  // The summary's steadiness is the records' own: the largest change of the tracked heading.
  double largest = 0;
  for (size_t i = 1; i < records.size(); ++i)
    largest = std::max(largest, std::abs(records[i]["tracking"]["heading_deg"].get<double>() -
                                         records[i - 1]["tracking"]["heading_deg"].get<double>()));
  ASSERT_TRUE(summary.steadiness.has_value());
  EXPECT_EQ(summary.steadiness->follow, 4);
  EXPECT_EQ(summary.steadiness->tracked_heading_change_deg.count, 3);
  EXPECT_NEAR(summary.steadiness->tracked_heading_change_deg.max, largest, 1e-3);  // records round to 0.001
  const auto summary_json = nlohmann::json::parse(std::ifstream(dir + "/out/summary.json"));
  EXPECT_EQ(summary_json["steadiness"]["state_changes"], 0);
  EXPECT_EQ(summary_json["steadiness"]["tracked_heading_change_deg"]["count"], 3);
}

// A live camera that delivers frames, falls silent, then ends: its frames are
// tracked on their capture times, and each silence of no_frames_s is a
// record with the stop "no frames".
TEST(RunNavigator, ALiveCameraThatFallsSilentStopsWithNoFrames) {
  FieldScene scene;
  scene.size = {320, 180};
  const cv::Mat frame = RenderFieldScene(scene).image;
  std::atomic<int> calls{0};
  const auto silent_until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::atomic<bool> silent{false};
  std::chrono::steady_clock::time_point silence_start;
  auto source = OpenLiveSource(
      [&](cv::Mat& out) {
        const int n = calls++;
        if (n < 4) {
          std::this_thread::sleep_for(std::chrono::milliseconds(30));
          out = frame.clone();
          return Grab::kFrame;
        }
        if (!silent) {
          silence_start = std::chrono::steady_clock::now();
          silent = true;
        }
        const auto now = std::chrono::steady_clock::now();
        // 1.5 s: the navigator may still be on the last frames when the
        // silence starts (under qemu, a frame takes 0.1-0.3 s).
        if (now - silence_start > std::chrono::milliseconds(1500) || now > silent_until) return Grab::kEnd;
        return Grab::kNone;
      },
      "camera:fake");
  NavigatorOptions options;
  options.pipeline.method = Method::kClassical;
  options.stops.no_frames_s = 0.1;
  Navigator navigator(options);
  RunOptions run;
  run.output_dir = test::ScratchDir() + "/out";
  run.show_progress = false;
  const RunSummary summary = RunNavigator(std::move(source), "camera:fake", navigator, run);
  EXPECT_GE(summary.frames, 1);
  EXPECT_EQ(summary.frames + summary.dropped, 4);
  EXPECT_GE(summary.no_frame_stops, 2);
  const auto records = ReadRecords(summary.results_path);
  ASSERT_EQ(records.size(), static_cast<size_t>(summary.frames + summary.no_frame_stops));
  int silences = 0;
  double previous = -1;
  for (const auto& r : records) {
    EXPECT_GT(r["t"].get<double>(), previous);  // one clock, forward
    previous = r["t"].get<double>();
    if (r["frame"] == -1) {
      ++silences;
      EXPECT_EQ(r["state"], "stop");
      EXPECT_EQ(r["stop_reason"], "no frames");
    }
  }
  EXPECT_EQ(silences, summary.no_frame_stops);
  EXPECT_EQ(records.back()["stop_reason"], "no frames");
  const auto summary_json = nlohmann::json::parse(std::ifstream(run.output_dir + "/summary.json"));
  EXPECT_EQ(summary_json["no_frame_stops"], summary.no_frame_stops);
  EXPECT_EQ(summary_json["dropped_frames"], summary.dropped);
  const std::string report = ReadText(run.output_dir + "/report.html");
  EXPECT_THAT(report, HasSubstr("<title>stop: no frames</title>"));
  EXPECT_THAT(report, HasSubstr("no frames"));
}

// A run killed in this directory left its partial records, its partial log
// video, its pictures and a half-written one: the next run keeps them apart
// under their final names and writes its own outputs fresh.
TEST(RunNavigator, TheLeftoversOfAKilledRunAreSetAsideNotMixed) {
  const std::string dir = test::ScratchDir();
  const std::string out = dir + "/out";
  fs::create_directories(out + "/annotated");
  std::ofstream(out + "/results.jsonl.partial") << "{\"frame\": 0}\n{\"frame\": 1}\n";
  {
    AtomicVideoWriter killed(out + "/annotated.avi", 10);
    killed.Write(cv::Mat(90, 160, CV_8UC3, cv::Scalar(0, 100, 0)));
    std::error_code ec;
    fs::copy_file(AtomicVideoWriter::PartialPath(out + "/annotated.avi"), dir + "/left.avi", ec);
  }
  fs::rename(dir + "/left.avi", AtomicVideoWriter::PartialPath(out + "/annotated.avi"));
  std::ofstream(out + "/annotated/old.jpg") << "a picture";
  std::ofstream(out + "/annotated/half.jpg.partial") << "half a picture";
  FieldScene scene;
  scene.size = {320, 180};
  cv::imwrite(dir + "/new.png", RenderFieldScene(scene).image);

  RunOptions options;
  options.output_dir = out;
  options.show_progress = false;
  Navigator navigator = ClassicalNavigator();
  const RunSummary summary = RunNavigator(dir + "/new.png", navigator, options);
  ASSERT_THAT(summary.interrupted_run, HasSubstr(out + "/interrupted-"));
  const fs::path aside(summary.interrupted_run);
  EXPECT_EQ(ReadRecords((aside / "results.jsonl").string()).size(), 2u);
  EXPECT_TRUE(fs::exists(aside / "annotated.avi"));
  EXPECT_TRUE(fs::exists(aside / "annotated" / "old.jpg"));
  EXPECT_FALSE(fs::exists(aside / "annotated" / "half.jpg.partial"));
  EXPECT_FALSE(AnyPartialFile(out));
  const auto records = ReadRecords(summary.results_path);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_THAT(records[0]["source"].get<std::string>(), HasSubstr("new.png"));
  EXPECT_TRUE(fs::exists(out + "/annotated/new.jpg"));
  EXPECT_FALSE(fs::exists(out + "/annotated/old.jpg"));
  const auto summary_json = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_EQ(summary_json["interrupted_run"], summary.interrupted_run);
  // Nothing left over: nothing set aside.
  EXPECT_EQ(RunNavigator(dir + "/new.png", navigator, options).interrupted_run, "");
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

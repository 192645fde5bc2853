// End to end: the agronav binary on real field images, on a video made here,
// and on bad input. Each case checks the exit code, the messages and the files.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <thread>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "agronav/lane.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using nlohmann::json;

using Outcome = test::CliOutcome;
Outcome Agronav(const std::string& args) { return test::RunAgronav(args); }

std::vector<json> Records(const std::string& path) {
  std::ifstream in(path);
  std::vector<json> records;
  for (std::string line; std::getline(in, line);) records.push_back(json::parse(line));
  return records;
}

void ExpectSchema(const json& r, const std::string& line_kind = "row") {
  for (const char* key : {"source", "frame", "width", "height", "status", "reason", "line_kind", "line_source", "lines",
                          "horizon", "lane", "centerline", "steering", "timing_ms"})
    ASSERT_TRUE(r.contains(key)) << key << " in " << r.dump();
  const std::string status = r["status"];
  ASSERT_THAT((std::vector<std::string>{"ok", "no_lane", "error"}), ::testing::Contains(status));
  if (status == "error") return;
  // Where nothing else gave a lane, rows of the ground's structure may.
  EXPECT_EQ(r["line_kind"], r["line_source"] == "structure" ? "row" : line_kind) << r.dump();
  const double w = r["width"], h = r["height"];
  for (const json& l : r["lines"]) {
    // Border to border: each endpoint lies on the image border.
    for (const auto& [xk, yk] : {std::pair{"x1", "y1"}, std::pair{"x2", "y2"}}) {
      const double x = l[xk], y = l[yk];
      const double gap = std::min({std::abs(x), std::abs(y), std::abs(w - 1 - x), std::abs(h - 1 - y)});
      EXPECT_LT(gap, 1e-6) << l.dump();
    }
    EXPECT_TRUE(l["score"].is_number());
  }
  if (status == "ok") {
    EXPECT_TRUE(r["reason"].is_null());
    EXPECT_EQ(r["lane"]["left"].size(), 4u);
    EXPECT_GE(r["centerline"]["points"].size(), 2u);
    for (const char* key : {"offset_px", "offset", "heading_deg"}) EXPECT_TRUE(r["steering"][key].is_number());
  } else {
    EXPECT_TRUE(r["reason"].is_string());
    EXPECT_TRUE(r["steering"].is_null());
  }
  for (const char* key : {"segmentation", "lines", "total"}) EXPECT_GE(r["timing_ms"][key].get<double>(), 0);
}

Line LineOf(const json& l) { return Line{{l["x1"], l["y1"]}, {l["x2"], l["y2"]}}; }

// Mean distance in the lower half from a line to the nearest labelled row pixel.
double DistanceToLabelledRows(const Line& line, const cv::Mat& label) {
  cv::Mat background = label < 128, distance;
  cv::distanceTransform(background, distance, cv::DIST_L2, 3);
  double sum = 0;
  int n = 0;
  for (int y = label.rows / 2; y < label.rows; y += 4) {
    const int x = static_cast<int>(std::lround(*XAtRow(line, y)));
    if (x < 0 || x >= label.cols) continue;
    sum += distance.at<float>(y, x);
    ++n;
  }
  return n ? sum / n : 1e9;
}

TEST(Cli, EveryCommandHasHelp) {
  for (const char* command :
       {"--help", "run --help", "demo --help", "sim --help", "train lines --help", "bench lines --help"}) {
    const Outcome o = Agronav(command);
    EXPECT_EQ(o.exit_code, 0) << command;
    EXPECT_THAT(o.output, HasSubstr("--")) << command;
  }
  EXPECT_THAT(Agronav("run --help").output, HasSubstr("--threads"));
  EXPECT_NE(Agronav("").exit_code, 0);  // a subcommand is required
}

// CRDLD: on a fixed sample (ids 0, 10, ..., 390) the lane's two boundaries
// must lie on labelled crop rows in at least a quarter of the images. The
// classical baseline is weak here (the camera straddles a row, so one lane
// boundary is a steep side row): about 35% over 104 training images.
TEST(Cli, RunOnRealCropRowImages) {
  const std::string dir = test::ScratchDir();
  fs::create_directories(dir + "/in");
  std::vector<std::string> ids;
  for (int id = 0; id < 400; id += 10) {
    const std::string image = test::SharedData("crdld-train/image/" + std::to_string(id) + ".jpg");
    if (!fs::exists(image)) continue;
    fs::copy_file(image, dir + "/in/" + std::to_string(id) + ".jpg");
    ids.push_back(std::to_string(id));
  }
  ASSERT_GE(ids.size(), 30u) << "crdld-train sample missing";
  const Outcome o = Agronav("run --input " + dir + "/in --output " + dir + "/out --threads 2");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto records = Records(dir + "/out/results.jsonl");
  ASSERT_EQ(records.size(), ids.size());
  int plausible = 0;
  for (const json& r : records) {
    ExpectSchema(r);
    const std::string stem = fs::path(r["source"].get<std::string>()).stem().string();
    EXPECT_TRUE(fs::exists(dir + "/out/annotated/" + stem + ".jpg")) << stem;
    if (r["status"] != "ok") continue;
    cv::Mat label = cv::imread(test::SharedData("crdld-train/label/" + stem + ".jpg"), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(label.empty());
    const double tolerance = 0.04 * label.cols;
    const bool left = DistanceToLabelledRows(LineOf(r["lane"]["left"]), label) < tolerance;
    const bool right = DistanceToLabelledRows(LineOf(r["lane"]["right"]), label) < tolerance;
    plausible += left && right;
  }
  EXPECT_GE(plausible, static_cast<int>(ids.size()) / 4) << o.output;
  std::printf("plausible lanes: %d of %zu CRDLD images\n", plausible, ids.size());

  // perspective-veg: both frames show a clear lane.
  const Outcome pv = Agronav("run --input " + test::SharedData("perspective-veg/crop_row_538.JPG") + " --output " +
                             dir + "/pv");
  ASSERT_EQ(pv.exit_code, 0) << pv.output;
  const auto pv_records = Records(dir + "/pv/results.jsonl");
  ASSERT_EQ(pv_records.size(), 1u);
  ExpectSchema(pv_records[0]);
  EXPECT_EQ(pv_records[0]["status"], "ok");
  EXPECT_LT(std::abs(pv_records[0]["steering"]["offset"].get<double>()), 0.25);
}

// A rendered video with known camera motion: the reported offset follows the
// true one, frame by frame.
TEST(Cli, RunOnAGeneratedVideo) {
  const std::string dir = test::ScratchDir();
  const std::string video = dir + "/field.avi";
  FieldScene scene;
  scene.size = {480, 270};
  cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(480, 270));
  ASSERT_TRUE(writer.isOpened());
  std::vector<double> true_offsets;
  for (int i = 0; i < 12; ++i) {
    scene.camera.forward_m = 0.1 * i;
    scene.camera.lateral_offset_m = 0.012 * (i - 6);
    const RenderedField field = RenderFieldScene(scene);
    writer.write(field.image);
    std::vector<ScoredLine> rows;
    for (const Line& l : field.truth.row_lines) rows.push_back({l, 1.0, {}});
    const LaneEstimate truth = EstimateLane(rows, scene.size, {});  // the classical method reports row lanes
    ASSERT_EQ(truth.status, LaneStatus::kOk);
    true_offsets.push_back(truth.steering->offset);
  }
  writer.release();

  const Outcome o = Agronav("run --input " + video + " --output " + dir + "/out");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("12 frames"));
  const auto records = Records(dir + "/out/results.jsonl");
  ASSERT_EQ(records.size(), true_offsets.size());
  for (size_t i = 0; i < records.size(); ++i) {
    ExpectSchema(records[i]);
    EXPECT_EQ(records[i]["frame"], static_cast<int>(i));
    ASSERT_EQ(records[i]["status"], "ok") << records[i]["reason"];
    EXPECT_NEAR(records[i]["steering"]["offset"].get<double>(), true_offsets[i], 0.02) << "frame " << i;
  }
  cv::VideoCapture annotated(dir + "/out/annotated.avi");
  ASSERT_TRUE(annotated.isOpened());
  EXPECT_EQ(static_cast<int>(annotated.get(cv::CAP_PROP_FRAME_COUNT)), 12);
  EXPECT_TRUE(fs::exists(dir + "/out/summary.json"));
}

size_t LineCount(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// Issue 20's goal for a power cut: SIGKILL in the middle of a video leaves
// every processed frame as a whole JSONL line and an annotated log that plays
// at least 95% of them; the next run into the directory sets both aside.
TEST(Cli, AKilledRunLeavesWholeRecordsAndAPlayableLog) {
  const std::string dir = test::ScratchDir();
  ASSERT_EQ(Agronav("synth --count 200 --out " + dir + "/seq --preset ground --size 640x360 --sequence --seed 4").exit_code, 0);
  const std::string out = dir + "/out", records = out + "/results.jsonl.partial";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string input = dir + "/seq/sequence.mp4";
    execl(AGRONAV_BINARY, AGRONAV_BINARY, "run", "--input", input.c_str(), "--output", out.c_str(), "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (LineCount(records) < 40 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";

  std::ifstream in(records);
  std::string text{std::istreambuf_iterator<char>(in), {}};
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');  // no torn last line
  const std::vector<json> lines = Records(records);  // each one parses
  ASSERT_GE(lines.size(), 40u);
  for (size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i]["frame"], static_cast<int>(i));
  cv::VideoCapture log(out + "/.annotated.partial.avi", cv::CAP_FFMPEG);
  ASSERT_TRUE(log.isOpened());
  size_t playable = 0;
  for (cv::Mat frame; log.read(frame);) ++playable;
  EXPECT_GE(static_cast<double>(playable), 0.95 * static_cast<double>(lines.size()));

  const Outcome again = Agronav("run --input " + dir + "/seq/images/000000.jpg --output " + out);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("interrupted run"));
  EXPECT_THAT(again.output, HasSubstr("(method fused, tracking auto,"));
  std::vector<fs::path> aside;
  for (const auto& entry : fs::directory_iterator(out))
    if (entry.path().filename().string().rfind("interrupted-", 0) == 0) aside.push_back(entry.path());
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(Records((aside[0] / "results.jsonl").string()).size(), lines.size());
  EXPECT_TRUE(fs::exists(aside[0] / "annotated.avi"));
  EXPECT_EQ(Records(out + "/results.jsonl").size(), 1u);
}

TEST(Cli, BadInputGetsAClearMessageAndExitCode) {
  const std::string dir = test::ScratchDir();
  Outcome o = Agronav("run --input " + dir + "/missing.jpg --output " + dir + "/o1");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr(dir + "/missing.jpg"));

  fs::create_directories(dir + "/empty");
  o = Agronav("run --input " + dir + "/empty --output " + dir + "/o2");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("no images"));

  fs::create_directories(dir + "/bad");
  std::ofstream(dir + "/bad/x.jpg") << "\xFF\xD8 not really";
  o = Agronav("run --input " + dir + "/bad --output " + dir + "/o3");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("x.jpg"));
  EXPECT_THAT(o.output, HasSubstr("could be processed"));
  EXPECT_EQ(Records(dir + "/o3/results.jsonl").at(0)["status"], "error");

  // A truncated video: the frames before the cut are processed, or the file
  // is refused; never a crash or a hang.
  const std::string video = dir + "/cut.avi";
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(320, 180));
    FieldScene scene;
    scene.size = {320, 180};
    const cv::Mat frame = RenderFieldScene(scene).image;
    for (int i = 0; i < 20; ++i) writer.write(frame);
  }
  fs::resize_file(video, fs::file_size(video) / 2);
  o = Agronav("run --input " + video + " --output " + dir + "/o4");
  EXPECT_LT(o.exit_code, 2) << o.output;
  if (o.exit_code == 0) EXPECT_THAT(o.output, HasSubstr("frames"));
  else EXPECT_THAT(o.output, HasSubstr("cut.avi"));

  std::ofstream(dir + "/file") << "x";
  o = Agronav("run --input " + test::SharedData("perspective-veg/crop_row_538.JPG") + " --output " + dir + "/file/out");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("cannot create output directory"));

  std::ofstream(dir + "/bad.yaml") << "lane: {top_fractoin: 0.5}\n";
  o = Agronav("run --input " + dir + "/bad --output " + dir + "/o5 --config " + dir + "/bad.yaml");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("lane.top_fractoin"));

  o = Agronav("run --input " + dir + "/bad --output " + dir + "/o6 --method learned");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("learned"));
}

TEST(Cli, EvalCommandsWriteMetrics) {
  const std::string dir = test::ScratchDir();
  Outcome o = Agronav("eval lines --dataset crdld:" + test::SharedData("crdld-train") + ":val --output " + dir +
                      "/lines --worst 2");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("Avg. F"));
  const json lines = json::parse(std::ifstream(dir + "/lines/metrics.json"));
  EXPECT_EQ(lines["images"], 124);
  EXPECT_GT(lines["mean_f"].get<double>(), 0.0);
  EXPECT_LE(lines["mean_f"].get<double>(), 1.0);
  EXPECT_EQ(lines["f"].size(), 99u);
  EXPECT_TRUE(fs::exists(dir + "/lines/per_image.csv"));

  o = Agronav("eval seg --dataset perspective-veg:" + test::SharedData("perspective-veg") + " --output " + dir + "/seg");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("mIoU"));
  const json seg = json::parse(std::ifstream(dir + "/seg/metrics.json"));
  EXPECT_GT(seg["iou"]["vegetation"].get<double>(), 0.5);

  o = Agronav("eval centerline --dataset crdld:" + test::SharedData("crdld-train") + ":val --output " + dir + "/cl");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("heading error"));

  o = Agronav("eval lines --dataset crdld:" + dir + "/nowhere --output " + dir + "/bad");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("nowhere"));
  o = Agronav("eval seg --dataset banana:" + dir + " --output " + dir + "/bad");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("unknown segmentation data set kind"));
}

TEST(Cli, EvalReadsTheJsonlOfRun) {
  // `run` then `eval --predictions`: the records are found by file stem.
  const std::string dir = test::ScratchDir();
  const std::string data = test::SharedData("crdld-train");
  fs::create_directories(dir + "/images");
  for (const char* id : {"7", "17", "27", "37"}) fs::copy_file(data + "/image/" + id + ".jpg", dir + "/images/" + id + ".jpg");
  ASSERT_EQ(Agronav("run --input " + dir + "/images --output " + dir + "/run --no-annotated").exit_code, 0);
  const auto records = Records(dir + "/run/results.jsonl");
  ASSERT_EQ(records.size(), 4u);
  Outcome o = Agronav("eval lines --dataset crdld:" + data + ":val --predictions " + dir + "/run/results.jsonl --output " +
                      dir + "/from_jsonl --worst 0");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const json from_jsonl = json::parse(std::ifstream(dir + "/from_jsonl/metrics.json"));
  // Only 4 of the 124 images have predictions: the lines predicted are theirs.
  long long predicted = 0;
  for (const json& r : records) predicted += static_cast<long long>(r["lines"].size());
  EXPECT_EQ(from_jsonl["predicted_lines"].get<long long>(), predicted);
}

TEST(Cli, DataPreviewDrawsASheet) {
  const std::string dir = test::ScratchDir();
  const Outcome o = Agronav("data preview --dataset cwfid:" + test::SharedData("cwfid") + ":test --count 3 --output " +
                            dir + "/sheet.png");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("21 samples"));
  const cv::Mat sheet = cv::imread(dir + "/sheet.png");
  EXPECT_EQ(sheet.cols, 3 * 320 + 2 * 4);
  EXPECT_NE(Agronav("data preview --dataset crdld:" + dir + "/none --output " + dir + "/x.png").exit_code, 0);
}

TEST(Cli, SynthSetsFeedRunAndEval) {
  const std::string dir = test::ScratchDir();
  Outcome o = Agronav("synth --count 20 --out " + dir + "/set --preset ground --size 320x180 --seed 9");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("20 ground row-crop images"));
  o = Agronav("eval centerline --dataset synth:" + dir + "/set --output " + dir + "/cl --worst 1");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const json cl = json::parse(std::ifstream(dir + "/cl/metrics.json"));
  EXPECT_GT(cl["true_lanes"].get<int>(), 10);
  o = Agronav("eval seg --dataset agroscapes:" + dir + "/set:val --space adaptation --output " + dir + "/seg --worst 1");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  o = Agronav("eval lines --dataset synth-rows:" + dir + "/set --output " + dir + "/rows --worst 1");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  // The same seed gives the same set.
  ASSERT_EQ(Agronav("synth --count 3 --out " + dir + "/again --preset ground --size 320x180 --seed 9").exit_code, 0);
  std::ifstream a(dir + "/set/boundaries/000002.txt"), b(dir + "/again/boundaries/000002.txt");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));

  o = Agronav("synth --count 12 --out " + dir + "/seq --preset aerial --size 320x180 --sequence");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  o = Agronav("run --input " + dir + "/seq/sequence.mp4 --output " + dir + "/seqrun");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(Records(dir + "/seqrun/results.jsonl").size(), 12u);
  EXPECT_NE(Agronav("synth --count 2 --out " + dir + "/x --size 10x10").exit_code, 0);
  EXPECT_NE(Agronav("synth --count 2 --out " + dir + "/x --preset orbit").exit_code, 0);
}

TEST(Cli, TrainSegThenRunTheLearnedMethod) {
  const std::string dir = test::ScratchDir();
  ASSERT_EQ(Agronav("synth --count 10 --out " + dir + "/set --preset ground --size 160x96 --seed 4").exit_code, 0);
  std::ofstream(dir + "/train.yaml") << "architecture: mobilenetv3-small-lraspp\nclasses: agroscapes\n"
                                        "stages: [{name: synthetic, iterations: 6, sources: [{dataset: 'agroscapes:"
                                     << dir << "/set:train'}]}]\nvalidation: ['agroscapes:" << dir
                                     << "/set:val']\nbatch_size: 2\ncrop: [64, 64]\nvalidate_every: 3\n"
                                        "checkpoint_every: 3\nvalidation_width: 160\noutput_dir: "
                                     << dir << "/model\n";
  Outcome o = Agronav("train seg --config " + dir + "/train.yaml --stop-after 3");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  o = Agronav("train seg --config " + dir + "/train.yaml --resume");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("best validation mIoU"));
  for (const char* file : {"best.agronav", "last.agronav", "checkpoint.pt", "train_log.csv", "training_curve.png"})
    EXPECT_TRUE(fs::exists(dir + "/model/" + file)) << file;

  o = Agronav("run --input " + dir + "/set/images --output " + dir + "/run --method learned --seg-model " + dir +
              "/model/last.agronav --max-frames 3");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto records = Records(dir + "/run/results.jsonl");
  ASSERT_EQ(records.size(), 3u);
  for (const json& r : records) ExpectSchema(r);

  o = Agronav("pseudo-label --model " + dir + "/model/last.agronav --images " + dir + "/set/images --out " + dir +
              "/pseudo --threshold 0.5 --min-share 0.0 --input-width 160");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("10 images labelled"));
  EXPECT_TRUE(fs::exists(dir + "/pseudo/report.csv"));
  EXPECT_TRUE(fs::exists(dir + "/pseudo/splits/train.txt"));
  // A per-class threshold: its form is checked by the command, its range by
  // the options, both before any image is labelled.
  const std::string pseudo = "pseudo-label --model " + dir + "/model/last.agronav --images " + dir +
                             "/set/images --out " + dir + "/pseudo-bad --class-threshold ";
  o = Agronav(pseudo + "vegetation");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("expected CLASS=VALUE"));
  o = Agronav(pseudo + "vegetation=0.6x");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("expected CLASS=VALUE"));
  o = Agronav(pseudo + "vegetation=1.5");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("class threshold vegetation"));
  EXPECT_THAT(o.output, HasSubstr("must be in [0, 1]"));
  EXPECT_FALSE(fs::exists(dir + "/pseudo-bad/report.csv"));

  // int8: calibrated by quantize, then run; an uncalibrated model refuses.
  o = Agronav("quantize --model " + dir + "/model/last.agronav --input " + dir + "/set/images --frames 4 --out " + dir +
              "/int8.agronav --input-width 160");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("int8 layers calibrated on 4 frames"));
  o = Agronav("run --input " + dir + "/set/images --output " + dir + "/run-int8 --method learned --seg-model " + dir +
              "/int8.agronav --precision int8 --max-frames 3");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(Records(dir + "/run-int8/results.jsonl").size(), 3u);
  o = Agronav("run --input " + dir + "/set/images --output " + dir + "/run-int8-bad --method learned --seg-model " + dir +
              "/model/last.agronav --precision int8 --max-frames 1");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("agronav quantize"));
  Outcome wrong = Agronav("run --input " + dir + "/set/images --output " + dir + "/fp16 --precision fp16");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_THAT(wrong.output, HasSubstr("--precision"));
  std::ofstream(dir + "/broken.agronav") << "junk";
  o = Agronav("run --input " + dir + "/set/images --output " + dir + "/run2 --method learned --seg-model " + dir +
              "/broken.agronav");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("broken.agronav"));
  o = Agronav("bench seg --repeats 1 --no-training --architecture mobilenetv3-small-lraspp --profile 40");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("mobilenetv3-small-lraspp"));
  // The profile names the convolutions run through oneDNN directly.
  EXPECT_THAT(o.output, HasSubstr("agronav::InferenceConvolution"));
}

// Every backbone trains (a few iterations on small synthetic fields) and
// infers through the commands: train lines, resume, run --line-model, eval
// lines --line-model; then the benchmark prints its table.
TEST(Cli, TrainLinesThenRunAndEvalTheLineModel) {
  const std::string dir = test::ScratchDir();
  ASSERT_EQ(Agronav("synth --count 10 --out " + dir + "/set --preset ground --size 160x96 --seed 5").exit_code, 0);
  for (const std::string backbone : {"mobilenetv2", "resnet18", "resnet50"}) {
    const std::string out = dir + "/" + backbone;
    std::ofstream(out + ".yaml") << "backbone: " << backbone << "\nnumangle: 40\nnumrho: 48\ninput_size: [96, 96]\n"
                                 << "input: overlay\ntrain: ['synth:" << dir << "/set:train']\nvalidation: ['synth:" << dir
                                 << "/set:val']\niterations: 4\nbatch_size: 2\nvalidate_every: 2\ncheckpoint_every: 2\n"
                                 << "output_dir: " << out << "\n";
    Outcome o = Agronav("train lines --config " + out + ".yaml --stop-after 2");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    o = Agronav("train lines --config " + out + ".yaml --resume");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_THAT(o.output, HasSubstr("trained 4 iterations"));
    EXPECT_THAT(o.output, HasSubstr("best validation mean F"));
    for (const char* file : {"best.agronav", "last.agronav", "checkpoint.pt", "train_log.csv", "training_curve.png"})
      EXPECT_TRUE(fs::exists(out + "/" + file)) << backbone << " " << file;

    // The ResNets run in bfloat16: both precisions go through the pipeline.
    o = Agronav("run --method classical --input " + dir + "/set/images --output " + out + "-run --line-model " + out +
                "/last.agronav --max-frames 3" + (backbone == "mobilenetv2" ? "" : " --precision bf16"));
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const auto records = Records(out + "-run/results.jsonl");
    ASSERT_EQ(records.size(), 3u);
    for (const json& r : records) ExpectSchema(r, "boundary");  // the kind the model records
    if (backbone == "mobilenetv2") {  // a line model without --method: behind the classical overlay
      o = Agronav("run --input " + dir + "/set/images --output " + out + "-implied --line-model " + out +
                  "/last.agronav --max-frames 1");
      ASSERT_EQ(o.exit_code, 0) << o.output;
      EXPECT_EQ(Records(out + "-implied/results.jsonl").at(0)["method"], "classical");
    }

    o = Agronav("eval lines --method classical --dataset synth:" + dir + "/set --line-model " + out +
                "/last.agronav --output " + out +
                "-eval --line-threshold 0.3");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_THAT(o.output, HasSubstr("line model"));
    EXPECT_TRUE(fs::exists(out + "-eval/metrics.json"));
  }
  Outcome wrong = Agronav("run --input " + dir + "/set/images --output " + dir + "/fp16 --precision fp16");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_THAT(wrong.output, HasSubstr("--precision"));
  std::ofstream(dir + "/broken.agronav") << "junk";
  Outcome o = Agronav("run --method classical --input " + dir + "/set/images --output " + dir + "/bad --line-model " +
                      dir + "/broken.agronav");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("broken.agronav"));
  // The fused method has its own lines: a line model beside it is refused, with the way out.
  o = Agronav("run --method fused --input " + dir + "/set/images --output " + dir + "/both --line-model " + dir +
              "/broken.agronav");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("--method classical or learned"));
  std::ofstream(dir + "/bad.yaml") << "backbone: vgg16\ntrain: ['synth:" << dir << "/set']\noutput_dir: " << dir << "/vgg\n";
  o = Agronav("train lines --config " + dir + "/bad.yaml");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("vgg16"));

  o = Agronav("bench lines --repeats 1 --no-training --backbone mobilenetv2");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("DHT share"));
  EXPECT_THAT(o.output, HasSubstr("p5"));
}

// A flag overrides the config only when it is given on the command line.
TEST(Cli, AConfigsMethodStandsUnlessAFlagIsGiven) {
  const std::string dir = test::ScratchDir();
  const std::string image = test::SharedData("perspective-veg/crop_row_538.JPG");
  std::ofstream(dir + "/learned.yaml") << "method: learned\nseg_model: " << AGRONAV_SOURCE_DIR
                                      << "/models/seg-mobilenetv3-small.agronav\n";
  Outcome o = Agronav("run --input " + image + " --output " + dir + "/a --config " + dir + "/learned.yaml");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("method learned"));
  EXPECT_EQ(Records(dir + "/a/results.jsonl").at(0)["method"], "learned");
  std::ifstream summary(dir + "/a/summary.json");
  EXPECT_EQ(json::parse(summary)["method"], "learned");
  o = Agronav("run --input " + image + " --output " + dir + "/b --config " + dir + "/learned.yaml --method classical");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(Records(dir + "/b/results.jsonl").at(0)["method"], "classical");
}

// eval: the config's line_threshold holds unless --line-threshold is given.
TEST(Cli, EvalKeepsTheConfigsLineThreshold) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/strict.yaml") << "method: classical\nline_model: " << AGRONAV_SOURCE_DIR
                                      << "/models/lines-crdld-rows-mobilenetv2.agronav\nline_threshold: 0.999\n";
  const std::string data = "crdld:" + test::SharedData("crdld-train") + ":val";
  auto predicted = [](const std::string& output) {
    const size_t at = output.find(" predicted lines");
    EXPECT_NE(at, std::string::npos) << output;
    const size_t start = output.rfind('/', at) + 2;
    return std::stoi(output.substr(start, at - start));
  };
  Outcome strict = Agronav("eval lines --dataset " + data + " --config " + dir + "/strict.yaml --output " + dir +
                           "/strict --worst 0");
  ASSERT_EQ(strict.exit_code, 0) << strict.output;
  Outcome loose = Agronav("eval lines --dataset " + data + " --config " + dir + "/strict.yaml --line-threshold 0.1 " +
                          "--output " + dir + "/loose --worst 0");
  ASSERT_EQ(loose.exit_code, 0) << loose.output;
  EXPECT_LT(predicted(strict.output), predicted(loose.output) / 4) << strict.output << loose.output;
  EXPECT_GT(predicted(loose.output), 100);
}

TEST(Cli, AnAbsurdThreadCountIsRefusedAtOnce) {
  const std::string dir = test::ScratchDir();
  const Outcome o = Agronav("run --input " + test::SharedData("perspective-veg/crop_row_538.JPG") + " --output " +
                            dir + "/out --threads 100000");
  EXPECT_EQ(o.exit_code, 2) << o.output;  // a bad command line
  EXPECT_THAT(o.output, HasSubstr("threads"));
  EXPECT_FALSE(fs::exists(dir + "/out/results.jsonl"));
}

TEST(Cli, AnUnknownIsaSwitchIsABadCommandLine) {
  const Outcome o = Agronav("--help");
  EXPECT_EQ(o.exit_code, 0);
  const std::string command = "AGRONAV_ISA=avx-512 timeout 60 " + std::string(AGRONAV_BINARY) + " --help 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output(4096, '\0');
  output.resize(fread(output.data(), 1, output.size(), pipe));
  const int status = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_THAT(output, HasSubstr("AGRONAV_ISA"));
}

// --overlay-input: the frames are overlays; only the lines and the lane run.
TEST(Cli, OverlayInputRunsTheLineModelOnTheFrames) {
  const std::string dir = test::ScratchDir();
  const std::string lines = std::string(AGRONAV_SOURCE_DIR) + "/models/lines-crdld-rows-mobilenetv2.agronav";
  // A raw CRDLD frame stands in for an overlay: the line model must run on it as it is.
  const Outcome o = Agronav("run --overlay-input --line-model " + lines + " --input " + test::SharedData("crdld-train/image/7.jpg") +
              " --output " + dir + "/lines");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("overlay input"));
  const json r = Records(dir + "/lines/results.jsonl").at(0);
  ExpectSchema(r);
  EXPECT_GE(r["lines"].size(), 2u);
}

// The fused method end to end: a tiny model trained by `train fused`, then
// run with either line kind, and the pipeline benchmark on it.
TEST(Cli, TrainFusedThenRunTheFusedMethod) {
  const std::string dir = test::ScratchDir();
  Outcome o = Agronav("synth --count 12 --out " + dir + "/set --preset mixed --size 160x96 --seed 4");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::ofstream(dir + "/fused.yaml") << "numangle: 16\nnumrho: 20\ninput_size: [64, 64]\n"
                                     << "sources: [{dataset: 'synth:" << dir << "/set'}]\n"
                                     << "validation: {lines: ['synth:" << dir << "/set:val']}\n"
                                     << "iterations: 2\nbatch_size: 2\noptimizer: {warmup: 1}\n"
                                     << "output_dir: " << dir << "/model\n";
  o = Agronav("train fused --config " + dir + "/fused.yaml --threads 2");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("trained 2 iterations"));
  const std::string model = dir + "/model/last.agronav";
  for (const std::string kind : {"row", "boundary"}) {
    o = Agronav("run --method fused --model " + model + " --line-kind " + kind + " --input " + dir +
                "/set/images --output " + dir + "/run-" + kind + " --max-frames 3");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const auto records = Records(dir + "/run-" + kind + "/results.jsonl");
    ASSERT_EQ(records.size(), 3u);
    for (const json& r : records) {
      ExpectSchema(r, kind);
      EXPECT_EQ(r["method"], "fused");
    }
  }
  o = Agronav("bench pipeline --method fused --model " + model + " --input " + dir + "/set/images --frames 3");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("640x360"));
  EXPECT_THAT(o.output, HasSubstr("route "));
  o = Agronav("run --method fused --model " + dir + "/nothing.agronav --input " + dir + "/set/images --output " + dir +
              "/bad");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.output, HasSubstr("nothing.agronav"));
}

TEST(Cli, DemoWritesItsOutputs) {
  const std::string dir = test::ScratchDir();
  const Outcome o = Agronav("demo --output " + dir + "/demo --frames 6");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("agronav run --input"));
  EXPECT_TRUE(fs::exists(dir + "/demo/image/annotated/field.jpg"));
  EXPECT_TRUE(fs::exists(dir + "/demo/video/annotated.avi"));
  const auto records = Records(dir + "/demo/video/results.jsonl");
  ASSERT_EQ(records.size(), 6u);
  // The tracked navigator drives through the whole clip: a frame without its
  // own lane (the default model misses a boundary in 2 of these 6 cab-view
  // frames: its card's limits) is coasted through, never a stop.
  int own_lane = 0;
  for (const json& r : records) {
    EXPECT_NE(r["state"], "stop") << r.dump();
    own_lane += r["status"] == "ok";
  }
  EXPECT_EQ(records[0]["state"], "follow");
  EXPECT_GE(own_lane, 4);
}

// The closed loop with the shipped model: a person walks into the lane and a
// tractor crosses it on 30 m of rows; the vehicle stops for each before it
// could reach it (at 1 m/s, within 3.5 s of its entering the 5 m path; the
// goal of 0.5 s is measured by scripts/simulate_navigation.sh, not held
// here), raises no other stop, keeps to the lane and stops at the headland.
TEST(Cli, SimStopsForHazardsWithTheDefaultModel) {
  const std::string dir = test::ScratchDir();
  const Outcome o = Agronav("sim --output " + dir + "/sim --length 30 --hazards 2 --seed 3 --threads 2");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const json s = json::parse(std::ifstream(dir + "/sim/summary.json"));
  EXPECT_GE(s["hazards"]["total"].get<int>(), 1) << s.dump();
  EXPECT_EQ(s["hazards"]["stopped"], s["hazards"]["total"]) << s.dump();
  EXPECT_LE(s["hazards"]["max_delay_s"].get<double>(), 3.5) << s.dump();
  EXPECT_EQ(s["false_stops"], 0) << s.dump();
  EXPECT_EQ(s["departures"], 0) << s.dump();
  EXPECT_LT(s["cross_track_m"]["mean"].get<double>(), 0.05) << s.dump();
  EXPECT_GT(s["distance_m"].get<double>(), 30 - 5 - 1.5) << s.dump();
  EXPECT_TRUE(fs::exists(dir + "/sim/sim.mp4"));
  EXPECT_TRUE(fs::exists(dir + "/sim/cross_track.png"));
}

}  // namespace
}  // namespace agronav

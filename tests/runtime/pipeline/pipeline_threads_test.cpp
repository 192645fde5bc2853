// The thread-safety that pipeline.hpp states: two pipelines on two threads
// give the records of one pipeline frame by frame, and one pipeline shared
// by two threads gives each frame's result as a single caller gets it.
#include <gtest/gtest.h>

#include <functional>
#include <thread>
#include <utility>
#include <vector>

#include "test_support.hpp"
#include "agronav/image_io.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/results.hpp"

namespace agronav {
namespace {

// CRDLD frames (their numbering has gaps).
std::vector<cv::Mat> RealFrames() {
  std::vector<cv::Mat> frames;
  for (int i : {0, 2, 5, 10, 100, 200})
    frames.push_back(ReadImage(test::SharedData("crdld-train/image/" + std::to_string(i) + ".jpg")));
  return frames;
}

using Records = std::vector<std::string>;

// What a record says of a frame (its JSON line without the timings).
std::string Record(const FrameResult& result, long long index) {
  FrameResult untimed = result;
  untimed.timing = {};
  return ResultRecordJson("frame", index, untimed);
}

Records ProcessAll(const Pipeline& pipeline, const std::vector<cv::Mat>& frames) {
  Records records;
  for (size_t i = 0; i < frames.size(); ++i) records.push_back(Record(pipeline.Process(frames[i]), i));
  return records;
}

// The records of `first` and `second`, run at the same time on two threads.
std::pair<Records, Records> AtOnce(const std::function<Records()>& first, const std::function<Records()>& second) {
  Records a, b;
  std::thread one([&] { a = first(); });
  std::thread two([&] { b = second(); });
  one.join();
  two.join();
  return {a, b};
}

TEST(PipelineThreads, TwoPipelinesOnTwoThreadsGiveTheRecordsOfOne) {
  const std::vector<cv::Mat> frames = RealFrames();
  const Records alone = ProcessAll(Pipeline(PipelineOptions{}), frames);
  const Pipeline first{PipelineOptions{}}, second{PipelineOptions{}};
  const auto [a, b] = AtOnce([&] { return ProcessAll(first, frames); }, [&] { return ProcessAll(second, frames); });
  EXPECT_EQ(a, alone);
  EXPECT_EQ(b, alone);
}

TEST(PipelineThreads, OnePipelineSharedByTwoThreadsGivesEachFramesResult) {
  // Three rounds of the frames, so that the threads' calls overlap often
  // (without the models' lock, one run in three failed with two rounds).
  std::vector<cv::Mat> frames;
  for (int round = 0; round < 3; ++round)
    for (const cv::Mat& frame : RealFrames()) frames.push_back(frame);
  const Pipeline pipeline{PipelineOptions{}};
  const Records alone = ProcessAll(pipeline, frames);
  const auto [a, b] = AtOnce([&] { return ProcessAll(pipeline, frames); }, [&] { return ProcessAll(pipeline, frames); });
  EXPECT_EQ(a, alone);
  EXPECT_EQ(b, alone);
}

TEST(PipelineThreads, ClassicalPipelinesOnTwoThreadsGiveTheRecordsOfOne) {
  const std::vector<cv::Mat> frames = RealFrames();
  PipelineOptions classical;
  classical.method = Method::kClassical;
  const Pipeline pipeline(classical);
  const Records alone = ProcessAll(pipeline, frames);
  const auto [a, b] =
      AtOnce([&] { return ProcessAll(pipeline, frames); }, [&] { return ProcessAll(Pipeline(classical), frames); });
  EXPECT_EQ(a, alone);
  EXPECT_EQ(b, alone);
}

}  // namespace
}  // namespace agronav

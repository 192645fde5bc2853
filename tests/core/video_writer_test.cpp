#include "agronav/video_writer.hpp"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;

// Textured like a field (JPEG frames of tens of KB at 640x360).
cv::Mat NumberedFrame(int i, cv::Size size = {320, 180}) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG rng(i);
  rng.fill(frame, cv::RNG::UNIFORM, 30, 120);
  cv::circle(frame, {(i * 7) % size.width, size.height / 2}, 30, cv::Scalar(0, 200, 0), cv::FILLED);
  cv::putText(frame, std::to_string(i), {20, 60}, cv::FONT_HERSHEY_SIMPLEX, 1.5, cv::Scalar(255, 255, 255), 3);
  return frame;
}

int ReadableFrames(const std::string& path) {
  cv::VideoCapture capture(path, cv::CAP_FFMPEG);
  if (!capture.isOpened()) return 0;
  int n = 0;
  for (cv::Mat frame; capture.read(frame);) ++n;
  return n;
}

// What is on disk while the writer is still open is what a kill would
// leave: a Motion JPEG log plays up to its last frame or two (OpenCV's
// writer holds back at most a 32 KiB block).
TEST(AtomicVideoWriter, AMotionJpegLogPlaysBeforeItIsCommitted) {
  const std::string dir = test::ScratchDir();
  AtomicVideoWriter writer(dir + "/annotated.avi", 10);
  for (int i = 0; i < 40; ++i) writer.Write(NumberedFrame(i, {640, 360}));
  const std::string partial = AtomicVideoWriter::PartialPath(dir + "/annotated.avi");
  EXPECT_EQ(partial, dir + "/.annotated.partial.avi");
  EXPECT_GE(ReadableFrames(partial), 39);
  EXPECT_FALSE(fs::exists(dir + "/annotated.avi"));
  ASSERT_TRUE(writer.Commit());
  EXPECT_EQ(ReadableFrames(dir + "/annotated.avi"), 40);
  EXPECT_FALSE(fs::exists(partial));
}

TEST(AtomicVideoWriter, AnMp4AppearsWholeOnCommitAndNotAtAllWithout) {
  const std::string dir = test::ScratchDir();
  {
    AtomicVideoWriter writer(dir + "/clip.mp4", 10);
    for (int i = 0; i < 12; ++i) writer.Write(NumberedFrame(i));
    ASSERT_TRUE(writer.Commit());
  }
  EXPECT_EQ(ReadableFrames(dir + "/clip.mp4"), 12);
  {
    AtomicVideoWriter abandoned(dir + "/abandoned.mp4", 10);
    abandoned.Write(NumberedFrame(0));
  }
  EXPECT_FALSE(fs::exists(dir + "/abandoned.mp4"));
  EXPECT_FALSE(fs::exists(AtomicVideoWriter::PartialPath(dir + "/abandoned.mp4")));
  AtomicVideoWriter empty(dir + "/empty.avi", 10);
  EXPECT_FALSE(empty.Commit());
  AtomicVideoWriter resized(dir + "/resized.avi", 10);
  resized.Write(NumberedFrame(0));
  EXPECT_THROW(resized.Write(cv::Mat(90, 160, CV_8UC3, cv::Scalar(0))), OutputError);
}

}  // namespace
}  // namespace agronav

// A live source: always the newest frame, the stale ones dropped and
// counted, a bounded wait when the camera stalls, and the end passed on.
#include <atomic>
#include <chrono>
#include <thread>

#include "agronav/frame_source.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

// Frames whose pixels hold their number (mod 256), one every `period`.
std::function<Grab(cv::Mat&)> Counter(std::chrono::milliseconds period, int frames, std::atomic<int>& made) {
  return [period, frames, &made](cv::Mat& frame) {
    if (made >= frames) return Grab::kEnd;
    std::this_thread::sleep_for(period);
    frame = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(made++ % 256));
    return Grab::kFrame;
  };
}

TEST(LiveSource, AlwaysGivesTheNewestFrameAndCountsTheDropped) {
  std::atomic<int> made{0};
  auto source = OpenLiveSource(Counter(std::chrono::milliseconds(2), 200, made), "camera:test");
  EXPECT_TRUE(source->IsLive());
  EXPECT_TRUE(source->IsStream());
  long long previous = -1, taken = 0;
  FrameItem item;
  while (source->Next(item)) {
    ASSERT_TRUE(item.error.empty());
    EXPECT_EQ(item.source, "camera:test");
    EXPECT_GT(item.index, previous);
    // The frame is the one its index says: the newest when it was taken.
    EXPECT_EQ(item.bgr.at<cv::Vec3b>(0, 0)[0], item.index % 256);
    EXPECT_GE(item.capture_s, 0);
    previous = item.index;
    ++taken;
    std::this_thread::sleep_for(std::chrono::milliseconds(15));  // a slow navigator
  }
  EXPECT_EQ(previous, 199);  // the last frame is never lost
  EXPECT_GT(source->Dropped(), 0);
  EXPECT_EQ(taken + source->Dropped(), 200);
}

TEST(LiveSource, AStalledCameraTimesOutAndTheEndIsPassedOn) {
  std::atomic<int> calls{0};
  std::atomic<bool> finish{false};
  auto source = OpenLiveSource(
      [&](cv::Mat& frame) {
        if (finish) return Grab::kEnd;
        if (calls++ >= 2) return Grab::kNone;  // the camera stops delivering
        frame = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(7));
        return Grab::kFrame;
      },
      "camera:stall");
  FrameItem item;
  ASSERT_EQ(source->NextWithin(item, 5.0), FrameSource::Wait::kFrame);
  const auto start = std::chrono::steady_clock::now();
  if (source->NextWithin(item, 0.2) == FrameSource::Wait::kFrame) {
    ASSERT_EQ(item.index, 1);  // the second, if not taken yet
  }
  EXPECT_EQ(source->NextWithin(item, 0.2), FrameSource::Wait::kTimeout);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  finish = true;
  EXPECT_EQ(source->NextWithin(item, 5.0), FrameSource::Wait::kEnd);
}

}  // namespace
}  // namespace agronav

// The pictures: the tracked steering's marker lies where its offset says,
// and a frame without a track says so in red.
#include "agronav/annotate.hpp"

#include "test_support.hpp"

namespace agronav {
namespace {

NavState Tracked(double offset, TrackState state) {
  NavState s;
  s.frame.size = {320, 180};
  s.frame.overlay = cv::Mat(180, 320, CV_8UC3, cv::Scalar(40, 40, 40));
  s.frame.lane.reason = "no usable line";
  s.tracked.state = state;
  if (state == TrackState::kTracking || state == TrackState::kCoasting) {
    Steering steering;
    steering.offset = offset;
    steering.offset_px = offset * 320;
    s.tracked.steering = steering;
  }
  return s;
}

// The mean x of the pure green pixels in the bottom rows (the marker).
double MarkerX(const cv::Mat& image) {
  double sum = 0;
  int count = 0;
  for (int y = image.rows - 4; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      if (image.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 255, 0)) sum += x, ++count;
  return count ? sum / count : -1;
}

TEST(DrawState, TheMarkerIsAtTheTrackedLaneCentre) {
  for (const double offset : {-0.25, 0.0, 0.2}) {
    const cv::Mat image = DrawState(Tracked(offset, TrackState::kTracking));
    ASSERT_EQ(image.size(), cv::Size(320, 180));
    EXPECT_NEAR(MarkerX(image), 160 + offset * 320, 1.5) << offset;
  }
}

TEST(DrawState, NoTrackNoMarker) {
  const cv::Mat image = DrawState(Tracked(0, TrackState::kLost));
  EXPECT_LT(MarkerX(image), 0);
  // What the track adds to the frame's picture is the line of text, in red.
  const cv::Mat frame_only = DrawResult(Tracked(0, TrackState::kLost).frame);
  int added = 0, reddish = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (p == frame_only.at<cv::Vec3b>(y, x)) continue;
      ++added;
      reddish += p[2] > 120 && p[1] < 60 && p[0] < 60;
    }
  EXPECT_GT(added, 100);
  EXPECT_GT(reddish, 20);
}

}  // namespace
}  // namespace agronav

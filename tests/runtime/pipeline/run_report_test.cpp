#include "runtime/pipeline/run_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace agronav {
namespace {
using test::Occurrences;
using test::ReadText;
using ::testing::HasSubstr;

NavState Frame(double t, bool stop) {
  NavState s;
  s.timestamp_s = t;
  s.frame.lane.status = LaneStatus::kOk;
  s.frame.lane.steering = Steering{3, 0.01, 1.5};
  s.tracked.steering = s.frame.lane.steering;
  s.tracked.confidence = 1;
  s.state = stop ? DriveState::kStop : DriveState::kFollow;
  if (stop) s.stop_reason = StopReason::kHumanInPath;
  return s;
}

// Hours of camera: the curves thin out (one in 4 of 50,000 frames), every
// state change stays, and the pictures stop at six.
TEST(RunReport, ALongRunStaysBoundedAndKeepsEveryStop) {
  RunReport report(true);
  const cv::Mat picture(36, 64, CV_8UC3, cv::Scalar(0, 128, 0));
  int pictures_asked = 0;
  for (int i = 0; i < 50000; ++i) {
    const bool stop = i % 5000 >= 2500 && i % 5000 < 2510;  // ten stops of ten frames
    const NavState s = Frame(i * 0.05, stop);
    const bool wants = report.WantsPicture(s);
    pictures_asked += wants;
    report.AddFrame("cam", i, s, wants ? picture : cv::Mat());
  }
  NavigatorOptions options;
  options.pipeline.method = Method::kClassical;
  const Navigator navigator(options);
  RunSummary summary;
  summary.frames = summary.ok = 50000;
  summary.results_path = "results.jsonl";
  const std::string path = test::ScratchDir() + "/report.html";
  report.Write(path, summary, "camera 0", navigator);
  const std::string html = ReadText(path);
  EXPECT_EQ(pictures_asked, 6);  // the first frame, then the first frame of five stops
  EXPECT_EQ(Occurrences(html, "data:image/jpeg;base64,"), 6);
  EXPECT_THAT(html, HasSubstr("The curves show one frame in 4."));
  EXPECT_THAT(html, HasSubstr("<th>stops begun</th><td>10 (human in path 10)</td>"));
  EXPECT_EQ(Occurrences(html, "<title>stop: human in path</title>"), 10);
  EXPECT_EQ(Occurrences(html, "<title>follow</title>"), 11);
  EXPECT_THAT(html, HasSubstr("<th>duration</th><td>2500.0 s</td>"));
}

// Stills: no course over time; the images without a lane are listed.
TEST(RunReport, StillsListTheImagesWithoutALane) {
  RunReport report(false);
  for (int i = 0; i < 4; ++i) {
    NavState s = Frame(0, false);
    if (i % 2) {
      s.frame.lane = {};
      s.frame.lane.status = LaneStatus::kNoLane;
      s.state = DriveState::kStop;
      s.stop_reason = StopReason::kLaneLost;
    }
    report.AddFrame("img" + std::to_string(i) + ".jpg", i, s, cv::Mat());
  }
  NavigatorOptions options;
  options.pipeline.method = Method::kClassical;
  const Navigator navigator(options);
  RunSummary summary;
  summary.frames = 4;
  summary.ok = summary.no_lane = 2;
  const std::string path = test::ScratchDir() + "/report.html";
  report.Write(path, summary, "frames/", navigator);
  const std::string html = ReadText(path);
  EXPECT_THAT(html, HasSubstr("Images without a lane (2)"));
  EXPECT_THAT(html, HasSubstr("<td>img1.jpg</td>"));
  EXPECT_THAT(html, HasSubstr("<td>img3.jpg</td>"));
  EXPECT_THAT(html, testing::Not(HasSubstr("Drive state")));
  EXPECT_THAT(html, testing::Not(HasSubstr("stops begun")));
}

}  // namespace
}  // namespace agronav

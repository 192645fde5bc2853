// The navigator: per-frame results as the pipeline's, tracking on the
// frames of a moving camera, the tracking switch, and its YAML section.
#include "agronav/navigator.hpp"

#include <cmath>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "agronav/geometry.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

NavigatorOptions Classical(Tracking tracking) {
  NavigatorOptions options;
  options.pipeline.method = Method::kClassical;
  options.tracking = tracking;
  return options;
}

// A camera driving down a rendered field, 10 frames a second.
std::vector<cv::Mat> Drive(int frames) {
  std::vector<cv::Mat> out;
  FieldScene scene;
  scene.size = {320, 180};
  for (int i = 0; i < frames; ++i) {
    scene.camera.forward_m = 0.1 * i;
    scene.camera.lateral_offset_m = 0.002 * i;
    out.push_back(RenderFieldScene(scene).image);
  }
  return out;
}

TEST(Navigator, TracksTheLaneOfAMovingCamera) {
  const std::vector<cv::Mat> frames = Drive(12);
  Navigator navigator(Classical(Tracking::kOn));
  const Pipeline reference(Classical(Tracking::kOff).pipeline);
  for (size_t i = 0; i < frames.size(); ++i) {
    const NavState s = navigator.Update(frames[i], 0.1 * i);
    EXPECT_DOUBLE_EQ(s.timestamp_s, 0.1 * i);
    // The frame's own result is the pipeline's.
    ASSERT_TRUE(s.frame.lane.steering) << i;
    EXPECT_DOUBLE_EQ(s.frame.lane.steering->offset, reference.Process(frames[i]).lane.steering->offset) << i;
    ASSERT_EQ(s.tracked.state, TrackState::kTracking) << i << " " << s.tracked.reason;
    // The track stays within a measurement's noise of the frames.
    EXPECT_NEAR(s.tracked.steering->offset, s.frame.lane.steering->offset, 0.03) << i;
  }
  EXPECT_THROW(navigator.Update(frames[0], 0.5), InputError);  // time went back
}

// The frame with the rows either side of `lane` painted over in its soil:
// a wedge from the lane's vanishing point, 0.7 of the lane wide at the bottom.
cv::Mat WithoutTheLanesRows(const cv::Mat& frame, const LaneBoundaries& lane) {
  const double bottom = frame.rows - 1.0;
  const double left = *XAtRow(lane.left, bottom), right = *XAtRow(lane.right, bottom);
  const Point vanishing = *Intersection(lane.left, lane.right);
  const cv::Vec3b soil = frame.at<cv::Vec3b>(frame.rows - 1, static_cast<int>((left + right) / 2));
  cv::Mat out = frame.clone();
  for (const double x : {left, right}) {
    const std::vector<cv::Point> wedge = {{cvRound(vanishing.x), cvRound(vanishing.y)},
                                          {cvRound(x - 0.35 * (right - left)), frame.rows - 1},
                                          {cvRound(x + 0.35 * (right - left)), frame.rows - 1}};
    cv::fillConvexPoly(out, wedge, cv::Scalar(soil[0], soil[1], soil[2]));
  }
  return out;
}

// Frames whose lane's two rows are missing give a lane three rows wide: the
// navigator cuts it at the track's width and follows the middle cut (it
// used to refuse it as another lane, then stop for "lane lost", and a
// stopped vehicle sees the same frame for ever); after a loss, too.
TEST(Navigator, ALaneSpanningMissedRowsIsCutAtTheTracksWidth) {
  const std::vector<cv::Mat> frames = Drive(16);
  Navigator navigator(Classical(Tracking::kOn));
  const Pipeline pipeline(Classical(Tracking::kOff).pipeline);
  double t = 0;
  for (int i = 0; i < 6; ++i, t += 0.1) ASSERT_EQ(navigator.Update(frames[i], t).tracked.state, TrackState::kTracking) << i;
  const cv::Mat soil(frames[0].size(), CV_8UC3, cv::Scalar(60, 90, 120));
  for (int i = 6; i < 16; ++i, t += 0.1) {
    const FrameResult clean = pipeline.Process(frames[i]);
    ASSERT_TRUE(clean.lane.lane) << i;
    const cv::Mat painted = WithoutTheLanesRows(frames[i], *clean.lane.lane);
    const FrameResult alone = pipeline.Process(painted);
    ASSERT_TRUE(alone.lane.lane) << i;
    const double width = LaneWidth(*clean.lane.lane, clean.size);
    ASSERT_NEAR(LaneWidth(*alone.lane.lane, alone.size), 3 * width, 0.3 * width) << i;  // the rows beyond
    if (i == 11) {  // 1 s without a lane: the track is lost, the field's width kept
      for (int k = 0; k < 10; ++k, t += 0.1) navigator.Update(soil, t);
      ASSERT_EQ(navigator.Update(soil, t).tracked.state, TrackState::kLost);
      t += 0.1;
    }
    const NavState s = navigator.Update(painted, t);
    EXPECT_EQ(s.missed_rows, 2) << i;
    EXPECT_EQ(s.tracked.state, TrackState::kTracking) << i << " " << s.tracked.reason;
    EXPECT_EQ(s.state, DriveState::kFollow) << i;
    ASSERT_TRUE(s.frame.lane.steering) << i;
    // Within a measurement's noise of the clean frame's lane (the outer
    // rows' lines are a few pixels off); a neighbour's cut is a lane width away.
    EXPECT_NEAR(s.frame.lane.steering->offset, clean.lane.steering->offset, 0.03) << i;
    EXPECT_NEAR(LaneWidth(*s.frame.lane.lane, s.frame.size), width, 0.3 * width) << i;
  }
}

// A camera drifting across a row (rows at +-0.225 m of the lane's centre):
// past the row the lane at the bottom centre is the neighbour's. The
// navigator keeps the lane it follows until the bottom centre is lane_margin
// of a lane beyond it (0.3 of 0.45 m: 0.36 m), so the lane's offset runs on
// smoothly; without the margin it jumps by a lane at the row.
TEST(Navigator, KeepsItsLaneWhileTheCameraDriftsOverARow) {
  std::vector<cv::Mat> frames;
  FieldScene scene;
  scene.size = {320, 180};
  for (int i = 0; i < 12; ++i) {
    scene.camera.forward_m = 0.1 * i;
    scene.camera.lateral_offset_m = 0.10 + 0.02 * i;  // over the row at 0.225 from the sixth frame on
    frames.push_back(RenderFieldScene(scene).image);
  }
  auto largest_jump = [&](double margin) {
    NavigatorOptions options = Classical(Tracking::kOn);
    options.tracker.lane_margin = margin;
    Navigator navigator(options);
    double jump = 0, previous = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      const NavState s = navigator.Update(frames[i], 0.1 * i);
      EXPECT_TRUE(s.frame.lane.steering) << i;
      if (!s.frame.lane.steering) continue;
      if (i > 0) jump = std::max(jump, std::abs(s.frame.lane.steering->offset - previous));
      previous = s.frame.lane.steering->offset;
      if (margin > 0) {
        EXPECT_EQ(s.tracked.state, TrackState::kTracking) << i << " " << s.tracked.reason;
      }
    }
    return jump;
  };
  EXPECT_LT(largest_jump(0.3), 0.05);  // 2 cm a frame: about 0.015 of the width
  EXPECT_GT(largest_jump(0.0), 0.15);  // the neighbour's lane, a lane's width over
}

TEST(Navigator, WithTrackingOffEveryFrameStandsAlone) {
  const std::vector<cv::Mat> frames = Drive(3);
  Navigator navigator(Classical(Tracking::kOff));
  EXPECT_FALSE(navigator.tracking());
  for (size_t i = 0; i < frames.size(); ++i) {
    const NavState s = navigator.Update(frames[i], 1.0);  // no clock needed
    EXPECT_EQ(s.tracked.state, TrackState::kTracking);
    EXPECT_DOUBLE_EQ(s.tracked.steering->offset, s.frame.lane.steering->offset);
  }
  const cv::Mat soil(90, 160, CV_8UC3, cv::Scalar(60, 90, 120));
  const NavState none = navigator.Still(soil);
  EXPECT_EQ(none.tracked.state, TrackState::kSearching);
  EXPECT_FALSE(none.tracked.reason.empty());
}

// The renderer's camera written as a calibration: the lane found on its
// frame comes back on the ground as the camera's offset and yaw.
TEST(Navigator, ACalibratedCameraGivesTheGroundSteering) {
  FieldScene scene;
  scene.size = {640, 360};
  scene.camera.lateral_offset_m = 0.1;
  scene.camera.yaw_deg = 4;
  NavigatorOptions options = Classical(Tracking::kOff);
  CameraCalibration c;
  c.image = scene.size;
  c.fx = c.fy = (scene.size.width / 2.0) / std::tan(0.5 * scene.camera.hfov_deg * 3.14159265358979323846 / 180);
  c.cx = (scene.size.width - 1) / 2.0;
  c.cy = (scene.size.height - 1) / 2.0;
  c.height_m = scene.camera.height_m;
  c.pitch_deg = scene.camera.pitch_deg;
  c.roll_deg = scene.camera.roll_deg;
  options.camera = c;
  Navigator navigator(options);
  const NavState s = navigator.Still(RenderFieldScene(scene).image);
  ASSERT_TRUE(s.ground.has_value()) << s.frame.lane.reason;
  EXPECT_NEAR(s.ground->offset_m, -0.1, 0.04);
  EXPECT_NEAR(s.ground->heading_deg, -4, 1.5);
  // Uncalibrated: none.
  EXPECT_FALSE(Navigator(Classical(Tracking::kOff)).Still(RenderFieldScene(scene).image).ground.has_value());
}

TEST(Navigator, FollowsThenCoastsThenStopsWhenFramesStop) {
  const std::vector<cv::Mat> frames = Drive(3);
  Navigator navigator(Classical(Tracking::kOn));
  for (size_t i = 0; i < frames.size(); ++i) {
    const NavState s = navigator.Update(frames[i], 0.1 * i);
    EXPECT_EQ(s.state, DriveState::kFollow) << i;
    EXPECT_FALSE(s.stop_reason.has_value()) << i;
    ASSERT_TRUE(s.corridor.has_value()) << i;  // the path ahead of the lane
    ASSERT_TRUE(s.path.has_value()) << i;
    EXPECT_FALSE(s.path->human || s.path->vehicle || s.path->rows_end) << i;
  }
  // A frame without a lane: the track coasts, the vehicle with it.
  const cv::Mat soil(180, 320, CV_8UC3, cv::Scalar(60, 90, 120));
  EXPECT_EQ(navigator.Update(soil, 0.3).state, DriveState::kCoast);
  // The camera stalls: a stop, whatever the track does.
  const NavState missing = navigator.Missing(0.4);
  EXPECT_EQ(missing.state, DriveState::kStop);
  EXPECT_EQ(missing.stop_reason, StopReason::kNoFrames);
  // Past coast_s without a lane: lost.
  const NavState lost = navigator.Update(soil, 1.0);
  EXPECT_EQ(lost.state, DriveState::kStop);
  EXPECT_EQ(lost.stop_reason, StopReason::kLaneLost);
}

// A camera driving up to a headland: the navigator stops before the rows end
// and holds the stop until reset.
TEST(Navigator, StopsAtTheEndOfTheRow) {
  FieldScene scene;
  scene.size = {320, 180};
  scene.field.rows_end_m = 6;
  Navigator navigator(Classical(Tracking::kOn));
  double stopped_at = -1;
  for (int i = 0; i <= 60 && stopped_at < 0; ++i) {
    scene.camera.forward_m = 0.1 * i;
    const NavState s = navigator.Update(RenderFieldScene(scene).image, 0.1 * i);
    if (s.state == DriveState::kStop) {
      EXPECT_EQ(s.stop_reason, StopReason::kEndOfRow) << i;
      stopped_at = scene.camera.forward_m;
    }
  }
  ASSERT_GE(stopped_at, 0) << "no stop before the headland";
  // The default lookahead (half way to the vanishing point) sees a few metres ahead.
  EXPECT_GT(stopped_at, 1.0);
  EXPECT_LT(stopped_at, 6.0);
  scene.camera.forward_m = 0;  // back in the rows (the next one)
  EXPECT_EQ(navigator.Update(RenderFieldScene(scene).image, 10).stop_reason, StopReason::kEndOfRow);
  navigator.Reset();
  EXPECT_EQ(navigator.Update(RenderFieldScene(scene).image, 11).state, DriveState::kFollow);
}

TEST(LoadNavigatorOptions, ReadsTheStopsAndTheGroundTrackerAndRefusesTypos) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/run.yaml") << "method: classical\ntracking:\n  ground:\n    offset_noise: 0.05\n"
                                      "stops:\n  lookahead_m: 7\n  hazard_frames: 3\n";
  const NavigatorOptions options = LoadNavigatorOptions(dir + "/run.yaml");
  EXPECT_EQ(options.ground_tracker.offset_noise, 0.05);
  EXPECT_EQ(options.stops.lookahead_m, 7);
  EXPECT_EQ(options.stops.hazard_frames, 3);
  std::ofstream(dir + "/typo.yaml") << "stops:\n  lookahed_m: 7\n";
  try {
    LoadNavigatorOptions(dir + "/typo.yaml");
    ADD_FAILURE() << "a typo was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("stops.lookahed_m"));
  }
  std::ofstream(dir + "/bad.yaml") << "stops:\n  hazard_frames: 0\n";
  EXPECT_THROW(LoadNavigatorOptions(dir + "/bad.yaml"), ConfigError);
}

// YAML text (a file's merged with a robot's parameters) reads as a file
// does, and its errors name the origin given.
TEST(ParseNavigatorOptions, ReadsTextAndNamesItsOrigin) {
  const NavigatorOptions options = ParseNavigatorOptions("method: classical\ntracking: {mode: off}\n", "/agronav");
  EXPECT_EQ(options.pipeline.method, Method::kClassical);
  EXPECT_EQ(options.tracking, Tracking::kOff);
  for (const char* bad : {"tracking: {coast: 1}\n", "method: [unclosed\n"}) {
    try {
      ParseNavigatorOptions(bad, "/agronav");
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("/agronav"));
    }
  }
}

TEST(LoadNavigatorOptions, ReadsTheTrackingSectionAndRefusesTypos) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/run.yaml") << "method: classical\ntracking:\n  mode: off\n  coast_s: 1.5\n  lane_margin: 0.2\n"
                                       "  kind_width_tolerance: {structure: 0.5, boundary: 0.2}\n";
  const NavigatorOptions options = LoadNavigatorOptions(dir + "/run.yaml");
  EXPECT_EQ(options.pipeline.method, Method::kClassical);
  EXPECT_EQ(options.tracking, Tracking::kOff);
  EXPECT_DOUBLE_EQ(options.tracker.coast_s, 1.5);
  EXPECT_DOUBLE_EQ(options.tracker.lane_margin, 0.2);
  EXPECT_DOUBLE_EQ(options.tracker.WidthToleranceOf("structure"), 0.5);
  EXPECT_DOUBLE_EQ(options.tracker.WidthToleranceOf("boundary"), 0.2);
  EXPECT_DOUBLE_EQ(options.tracker.WidthToleranceOf("row"), options.tracker.width_tolerance);
  // The pipeline's own loader accepts the navigator's section in the same file.
  EXPECT_EQ(LoadPipelineOptions(dir + "/run.yaml").method, Method::kClassical);
  std::ofstream(dir + "/typo.yaml") << "tracking:\n  coast: 1.5\n";
  try {
    LoadNavigatorOptions(dir + "/typo.yaml");
    ADD_FAILURE() << "tracking.coast accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("typo.yaml"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("coast"));
  }
  std::ofstream(dir + "/mode.yaml") << "tracking:\n  mode: sometimes\n";
  EXPECT_THROW(LoadNavigatorOptions(dir + "/mode.yaml"), ConfigError);
  std::ofstream(dir + "/camera.yaml") << "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 505\n  cx: 320\n"
                                          "  cy: 240\n  distortion: [-0.2, 0.05, 0, 0]\n  height_m: 1.1\n  pitch_deg: 25\n";
  const NavigatorOptions calibrated = LoadNavigatorOptions(dir + "/camera.yaml");
  ASSERT_TRUE(calibrated.camera.has_value());
  EXPECT_DOUBLE_EQ(calibrated.camera->fy, 505);
  EXPECT_EQ(calibrated.camera->distortion.size(), 4u);
  EXPECT_EQ(calibrated.camera->image.height, 480);
  std::ofstream(dir + "/bad_camera.yaml") << "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n  cx: 900\n";
  try {
    LoadNavigatorOptions(dir + "/bad_camera.yaml");
    ADD_FAILURE() << "a principal point outside the frame accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bad_camera.yaml"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("camera.cx"));
  }
  std::ofstream(dir + "/bad_distortion.yaml") << "camera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n"
                                                  "  distortion: [0.1]\n";
  EXPECT_THROW(LoadNavigatorOptions(dir + "/bad_distortion.yaml"), ConfigError);
  EXPECT_FALSE(options.camera.has_value());
  // The shipped config is the defaults.
  const NavigatorOptions shipped = LoadNavigatorOptions(std::string(AGRONAV_SOURCE_DIR) + "/configs/run.yaml");
  EXPECT_EQ(shipped.tracking, Tracking::kAuto);
  EXPECT_DOUBLE_EQ(shipped.tracker.coast_s, LaneTrackerOptions{}.coast_s);
  EXPECT_DOUBLE_EQ(shipped.tracker.gate, LaneTrackerOptions{}.gate);
  EXPECT_EQ(shipped.tracker.reacquire_frames, LaneTrackerOptions{}.reacquire_frames);
  EXPECT_DOUBLE_EQ(shipped.tracker.lane_margin, LaneTrackerOptions{}.lane_margin);
  EXPECT_EQ(shipped.tracker.kind_width_tolerance, LaneTrackerOptions{}.kind_width_tolerance);
}

}  // namespace
}  // namespace agronav

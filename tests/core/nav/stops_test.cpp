// The stops: the corridor against hand-computed corners and the camera's own
// projection, hazard and vegetation counts against painted label maps, and
// the monitor's decisions over time.
#include "agronav/stops.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "agronav/camera.hpp"
#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

// Lines from (100, 299) and (300, 299) meeting at (200, 99), in a 400x300 frame.
LaneBoundaries ConvergingLane() { return {Line{{100, 299}, {200, 99}}, Line{{300, 299}, {200, 99}}}; }

TEST(CorridorOf, ReachesTheShareOfTheWayToTheVanishingPoint) {
  StopOptions o;
  o.lookahead_fraction = 0.5;
  o.corridor_margin = 0.25;
  const auto c = CorridorOf(ConvergingLane(), {400, 300}, o);
  ASSERT_TRUE(c.has_value());
  // Half way from row 299 to row 99; the lane is 200 px wide at the bottom
  // and 100 px at row 199, widened by a quarter on each side.
  EXPECT_NEAR(c->far_y, 199, 1e-9);
  const Point expected[4] = {{50, 299}, {350, 299}, {275, 199}, {125, 199}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(c->corners[i].x, expected[i].x, 1e-9) << i;
    EXPECT_NEAR(c->corners[i].y, expected[i].y, 1e-9) << i;
  }
}

TEST(CorridorOf, ParallelLinesReachTowardsTheTopAndCrossedOnesGiveNone) {
  StopOptions o;
  o.lookahead_fraction = 0.5;
  const auto c = CorridorOf({Line{{100, 0}, {100, 299}}, Line{{300, 0}, {300, 299}}}, {400, 300}, o);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->far_y, 149.5, 1e-9);
  // Lines in the wrong order at the bottom row.
  EXPECT_FALSE(CorridorOf({Line{{100, 0}, {300, 299}}, Line{{300, 0}, {100, 299}}}, {400, 300}, o).has_value());
  EXPECT_FALSE(CorridorOf({Line{{0, 100}, {399, 101}}, Line{{100, 0}, {300, 299}}}, {400, 300}, o).has_value());
}

TEST(CorridorOf, ACalibratedCameraLooksAheadInMetres) {
  CameraCalibration cal;
  cal.image = {640, 360};
  cal.fx = cal.fy = 450;
  cal.cx = 319.5;
  cal.cy = 179.5;
  cal.height_m = 1.0;
  cal.pitch_deg = 30;
  // Lines meeting high in the frame, so that the vanishing point does not clip.
  const LaneBoundaries lane{Line{{100, 359}, {320, -200}}, Line{{540, 359}, {320, -200}}};
  StopOptions o;
  CameraPose pose;
  pose.height_m = 1.0;
  pose.pitch_deg = 30;
  pose.focal_px = 450;
  pose.principal_x = 319.5;
  pose.principal_y = 179.5;
  const PinholeCamera camera(pose, {640, 360});
  double previous = 1e9;
  for (double metres : {2.5, 4.0, 6.0}) {
    o.lookahead_m = metres;
    const auto c = CorridorOf(lane, {640, 360}, o, &cal);
    ASSERT_TRUE(c.has_value()) << metres;
    EXPECT_NEAR(c->far_y, camera.Project(0, metres, 0)->y, 1e-6) << metres << " " << c->far_y;
    EXPECT_LT(c->far_y, previous);  // further is higher in the frame
    previous = c->far_y;
    // The same ground distance at half the resolution is at half the row
    // (of the calibrated frame's, whose pixel centres sit half a pixel apart).
    EXPECT_NEAR(CorridorOf(lane, {320, 180}, o, &cal)->far_y, c->far_y / 2, 1e-6);
  }
  // Beyond the top of the frame: the corridor stops inside it.
  o.lookahead_m = 30;
  const auto far = CorridorOf(lane, {640, 360}, o, &cal);
  ASSERT_TRUE(far.has_value());
  EXPECT_GE(far->far_y, 0);
  EXPECT_LT(far->far_y, previous);
}

// A soil label map with vegetation along the lane's two lines from the
// bottom up to row `rows_end` (exclusive).
cv::Mat FieldLabels(int rows_end) {
  cv::Mat labels(300, 400, CV_8UC1, cv::Scalar(adaptation::kSoil));
  cv::Mat rows(300, 400, CV_8UC1, cv::Scalar(0));
  cv::line(rows, {100, 299}, {200, 99}, cv::Scalar(255), 16);
  cv::line(rows, {300, 299}, {200, 99}, cv::Scalar(255), 16);
  rows.rowRange(0, rows_end).setTo(0);
  labels.setTo(adaptation::kVegetation, rows);
  return labels;
}

TEST(ObservePath, CountsPeopleAndVehiclesInsideTheCorridorOnly) {
  StopOptions o;
  const auto c = CorridorOf(ConvergingLane(), {400, 300}, o);
  ASSERT_TRUE(c.has_value());
  cv::Mat labels = FieldLabels(0);
  labels(cv::Rect(190, 250, 10, 20)).setTo(adaptation::kHuman);   // inside: 200 px
  labels(cv::Rect(5, 250, 10, 20)).setTo(adaptation::kHuman);     // beside the corridor
  labels(cv::Rect(195, 120, 10, 10)).setTo(adaptation::kVehicle); // beyond the lookahead
  const PathObservation p = ObservePath(labels, *c, o);
  EXPECT_EQ(p.human_pixels, 200);
  EXPECT_EQ(p.vehicle_pixels, 0);
  EXPECT_TRUE(p.human);
  EXPECT_FALSE(p.vehicle);
  // The corridor's area against OpenCV's filled polygon: equal to within its outline.
  cv::Mat filled(300, 400, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> corners;
  for (const Point& q : c->corners) corners.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
  cv::fillConvexPoly(filled, corners, cv::Scalar(1));
  EXPECT_NEAR(double(p.corridor_pixels), double(cv::countNonZero(filled)), 2 * cv::arcLength(corners, true));
  // Below the size threshold: no hazard.
  o.min_hazard_pixels = 201;
  EXPECT_FALSE(ObservePath(labels, *c, o).human);
  // A person standing inside the lookahead counts whole, though their body
  // rises above the corridor's far row; one standing beyond it does not.
  o.min_hazard_pixels = 20;
  cv::Mat tall = FieldLabels(0);
  tall(cv::Rect(190, 150, 10, 100)).setTo(adaptation::kHuman);  // feet at row 249
  tall(cv::Rect(120, 60, 10, 130)).setTo(adaptation::kVehicle);  // lowest row 189: beyond the far row 199
  const PathObservation q = ObservePath(tall, *c, o);
  EXPECT_EQ(q.human_pixels, 1000);
  EXPECT_EQ(q.vehicle_pixels, 0);
}

TEST(ObservePath, TheRowsEndWhereTheirVegetationStopsInsideTheCorridor) {
  StopOptions o;
  const auto c = CorridorOf(ConvergingLane(), {400, 300}, o);  // rows 199 .. 299
  ASSERT_TRUE(c.has_value());
  const PathObservation full = ObservePath(FieldLabels(0), *c, o);
  EXPECT_FALSE(full.rows_end);
  ASSERT_EQ(full.vegetation_cover.size(), 8u);
  for (double cover : full.vegetation_cover) EXPECT_GT(cover, 0.1);
  EXPECT_TRUE(ObservePath(FieldLabels(250), *c, o).rows_end);   // the rows stop half way
  EXPECT_FALSE(ObservePath(FieldLabels(190), *c, o).rows_end);  // beyond the lookahead
  // Something standing in front of the rows is no end of them.
  cv::Mat occluded = FieldLabels(0);
  occluded.rowRange(200, 250).setTo(adaptation::kHuman);
  EXPECT_FALSE(ObservePath(occluded, *c, o).rows_end);
  cv::Mat hidden = FieldLabels(250);
  hidden(cv::Rect(190, 210, 20, 30)).setTo(adaptation::kVehicle);  // a hazard hides what lies behind
  EXPECT_FALSE(ObservePath(hidden, *c, o).rows_end);
  // Bare soil (not in the rows at all) is no end of a row.
  cv::Mat soil(300, 400, CV_8UC1, cv::Scalar(adaptation::kSoil));
  EXPECT_FALSE(ObservePath(soil, *c, o).rows_end);
}

PathObservation Seen(bool human, bool vehicle = false, bool rows_end = false) {
  PathObservation p;
  p.human = human;
  p.vehicle = vehicle;
  p.rows_end = rows_end;
  return p;
}

TEST(StopMonitor, AHazardStopsAfterConsecutiveFramesAndClearsAfterClearS) {
  StopOptions o;
  o.hazard_frames = 2;
  o.clear_s = 1.0;
  StopMonitor m(o);
  EXPECT_EQ(m.Update(0.0, Seen(false), false), std::nullopt);
  EXPECT_EQ(m.Update(0.1, Seen(true), false), std::nullopt);  // one frame is not enough
  EXPECT_EQ(m.Update(0.2, Seen(false), false), std::nullopt);
  EXPECT_EQ(m.Update(0.3, Seen(true), false), std::nullopt);
  EXPECT_EQ(m.Update(0.4, Seen(true), false), StopReason::kHumanInPath);
  EXPECT_EQ(m.Update(0.5, Seen(false), false), StopReason::kHumanInPath);  // gone, not yet for clear_s
  EXPECT_EQ(m.Update(1.3, std::nullopt, false), StopReason::kHumanInPath);
  EXPECT_EQ(m.Update(1.5, Seen(false), false), std::nullopt);
  // A person outranks a vehicle; the vehicle remains when the person leaves.
  m.Update(2.0, Seen(true, true), false);
  EXPECT_EQ(m.Update(2.1, Seen(true, true), false), StopReason::kHumanInPath);
  EXPECT_EQ(m.Update(3.2, Seen(false, true), false), StopReason::kVehicleInPath);
}

TEST(StopMonitor, TheEndOfTheRowHoldsUntilReset) {
  StopOptions o;
  o.row_end_frames = 3;
  StopMonitor m(o);
  EXPECT_EQ(m.Update(0.0, Seen(false, false, true), false), std::nullopt);
  EXPECT_EQ(m.Update(0.1, Seen(false, false, true), false), std::nullopt);
  EXPECT_EQ(m.Update(0.2, Seen(false, false, true), false), StopReason::kEndOfRow);
  EXPECT_EQ(m.Update(0.3, Seen(false), true), StopReason::kEndOfRow);  // over the lane lost
  m.Reset();
  EXPECT_EQ(m.Update(0.4, Seen(false), false), std::nullopt);
  EXPECT_EQ(m.Update(0.5, std::nullopt, true), StopReason::kLaneLost);
}

TEST(StopMonitor, DisabledOnlyTheLaneStops) {
  StopOptions o;
  o.enabled = false;
  o.hazard_frames = 1;
  o.row_end_frames = 1;
  StopMonitor m(o);
  EXPECT_EQ(m.Update(0.0, Seen(true, true, true), false), std::nullopt);
  EXPECT_EQ(m.Update(0.1, Seen(true, true, true), true), StopReason::kLaneLost);
}

// The message of the ConfigError that Validate throws; "" when it accepts.
std::string Refusal(const StopOptions& o) {
  try {
    o.Validate();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(StopOptions, BadValuesNameTheField) {
  EXPECT_EQ(Refusal(StopOptions{}), "");
  StopOptions o;
  o.lookahead_fraction = 0;
  EXPECT_THAT(Refusal(o), ::testing::HasSubstr("stops.lookahead_fraction"));
  o = {};
  o.hazard_frames = 0;
  EXPECT_THAT(Refusal(o), ::testing::HasSubstr("stops.hazard_frames"));
  EXPECT_EQ(ToString(StopReason::kHumanInPath), "human in path");
  EXPECT_EQ(ToString(StopReason::kNoFrames), "no frames");
}

}  // namespace
}  // namespace agronav

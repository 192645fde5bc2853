// Ground steering from a calibrated camera: the lane centre line X = 0 seen
// by a camera with a known offset and yaw, projected (and distorted, with
// non-square pixels) by OpenCV's own model, must come back as that offset
// and yaw (the camera 0.1 m right, turned 5 deg right: -0.1 m, -5 deg).
#include "agronav/ground_steering.hpp"

#include <opencv2/calib3d.hpp>

#include "test_support.hpp"

namespace agronav {
namespace {

CameraCalibration Calibrated(std::vector<double> distortion, double fy_over_fx) {
  CameraCalibration c;
  c.image = {640, 360};
  c.fx = 420;
  c.fy = 420 * fy_over_fx;
  c.cx = 331;
  c.cy = 172;
  c.distortion = std::move(distortion);
  c.height_m = 1.3;
  c.pitch_deg = 28;
  c.roll_deg = 2;
  return c;
}

// The pixels of ground points (x, y) of the lane centre, as the calibrated
// camera at (lateral, 0, height) turned by yaw records them.
std::vector<Point> Seen(const CameraCalibration& c, double lateral_m, double yaw_deg, std::vector<double> ys) {
  CameraPose pose;
  pose.height_m = c.height_m;
  pose.pitch_deg = c.pitch_deg;
  pose.roll_deg = c.roll_deg;
  pose.yaw_deg = yaw_deg;
  pose.lateral_offset_m = lateral_m;
  pose.focal_px = 1;  // normalized coordinates
  pose.principal_x = pose.principal_y = 0;
  const PinholeCamera ideal(pose, c.image);
  std::vector<cv::Point3d> rays;
  for (const double y : ys) {
    const auto n = ideal.Project(0, y, 0);
    EXPECT_TRUE(n.has_value());
    rays.push_back({n->x, n->y, 1});
  }
  std::vector<cv::Point2d> pixels;
  const cv::Matx33d k(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, c.distortion, pixels);
  std::vector<Point> out;
  for (const cv::Point2d& p : pixels) out.push_back({p.x, p.y});
  return out;  // top (far) first, as a centerline
}

TEST(GroundSteeringCalibrated, RecoversTheCamerasOffsetAndYaw) {
  for (const auto& [distortion, fy_over_fx] :
       {std::pair<std::vector<double>, double>{{}, 1.0}, {{-0.28, 0.09, 0.001, -0.0005, -0.012}, 1.03},
        {{0.05, -0.01, 0, 0}, 0.98}}) {
    const CameraCalibration c = Calibrated(distortion, fy_over_fx);
    for (const auto& [lateral, yaw] : {std::pair<double, double>{0.1, 5}, {-0.07, -3}, {0, 0}}) {
      const std::vector<Point> centre = Seen(c, lateral, yaw, {6.0, 2.0});
      const auto g = GroundSteeringFrom(centre, c.image, c);
      ASSERT_TRUE(g.has_value());
      EXPECT_NEAR(g->offset_m, -lateral, 2e-3) << distortion.size() << " " << lateral << " " << yaw;
      EXPECT_NEAR(g->heading_deg, -yaw, 0.05) << distortion.size() << " " << lateral << " " << yaw;
      // A frame at half the calibrated size: the same lane.
      std::vector<Point> half;
      for (const Point& p : centre) half.push_back({p.x / 2, p.y / 2});
      const auto h = GroundSteeringFrom(half, {320, 180}, c);
      ASSERT_TRUE(h.has_value());
      EXPECT_NEAR(h->offset_m, g->offset_m, 1e-9);
      EXPECT_NEAR(h->heading_deg, g->heading_deg, 1e-9);
    }
  }
}

TEST(GroundSteeringCalibrated, AboveTheHorizonOrTooFewPointsIsNothing) {
  CameraCalibration c = Calibrated({}, 1.0);
  c.pitch_deg = 10;  // the horizon at row cy - fy tan(10 deg) = 98
  EXPECT_FALSE(GroundSteeringFrom(std::vector<Point>{{320, 300}}, c.image, c).has_value());
  EXPECT_FALSE(GroundSteeringFrom(std::vector<Point>{{320, 60}, {320, 300}}, c.image, c).has_value());  // sky
  EXPECT_TRUE(GroundSteeringFrom(std::vector<Point>{{320, 140}, {320, 300}}, c.image, c).has_value());
}

TEST(GroundSteeringCalibrated, ValidateNamesTheField) {
  CameraCalibration c = Calibrated({}, 1.0);
  EXPECT_NO_THROW(c.Validate());
  c.distortion = {0.1, 0.2, 0.3};
  try {
    c.Validate();
    ADD_FAILURE() << "3 distortion values accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("camera.distortion"));
  }
  c = Calibrated({}, 1.0);
  c.pitch_deg = 0;
  EXPECT_THROW(c.Validate(), ConfigError);
  c = Calibrated({}, 1.0);
  c.cx = 700;
  EXPECT_THROW(c.Validate(), ConfigError);
}

// Hand-computed arcs: on the centre line and along it, none; 0.1 m left of
// it (the lane centre to the right) at 1.5 m, 2 * 0.1 / 1.5^2; turned 90
// degrees away from a lane straight ahead, the arc through the point 1.5 m
// to the right (e = 0): 2 * 1.5 / 1.5^2.
TEST(PursuitCurvature, HandComputedArcs) {
  EXPECT_DOUBLE_EQ(PursuitCurvature({0.0, 0.0}, 1.5), 0.0);
  EXPECT_NEAR(PursuitCurvature({0.1, 0.0}, 1.5), 0.2 / 2.25, 1e-12);
  EXPECT_NEAR(PursuitCurvature({-0.1, 0.0}, 1.5), -0.2 / 2.25, 1e-12);
  EXPECT_NEAR(PursuitCurvature({0.0, 90.0}, 1.5), 2 / 1.5, 1e-12);
  // Farther off than the look-ahead: straight at the foot of the perpendicular.
  EXPECT_NEAR(PursuitCurvature({3.0, 0.0}, 1.5), 2 * 3.0 / 2.25, 1e-12);
}

}  // namespace
}  // namespace agronav

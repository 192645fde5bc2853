#include "agronav/camera.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace agronav {
namespace {

TEST(PinholeCamera, ProjectsGroundPointsToHandComputedPixels) {
  // Camera 1 m high looking straight down, 90 degree field of view, 101x101:
  // fx = 50.5 / tan(45) = 50.5, principal point (50, 50). Image "up" is +Y.
  CameraPose pose;
  pose.height_m = 1.0;
  pose.pitch_deg = 90.0;
  pose.hfov_deg = 90.0;
  const PinholeCamera camera(pose, {101, 101});
  const auto centre = camera.Project(0, 0, 0);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, 50, 1e-9);
  EXPECT_NEAR(centre->y, 50, 1e-9);
  const auto right = camera.Project(0.5, 0, 0);  // 0.5 m right at 1 m depth: 0.5 * 50.5 px
  EXPECT_NEAR(right->x, 50 + 25.25, 1e-9);
  EXPECT_NEAR(right->y, 50, 1e-9);
  const auto ahead = camera.Project(0, 0.2, 0);  // forward is up in the image
  EXPECT_NEAR(ahead->x, 50, 1e-9);
  EXPECT_NEAR(ahead->y, 50 - 0.2 * 50.5, 1e-9);
  EXPECT_NEAR(camera.Depth(0, 0, 0), 1.0, 1e-12);
}

TEST(PinholeCamera, ForwardLookingHorizonAndDepth) {
  // Pitch 0: the horizon is the middle row; a ground point 2 m ahead of a
  // camera 1 m high is 0.5 * fx below it.
  CameraPose pose;
  pose.pitch_deg = 0;
  pose.hfov_deg = 90;
  const PinholeCamera camera(pose, {201, 101});
  const auto p = camera.Project(0, 2, 0);
  EXPECT_NEAR(p->y, 50 + 0.5 * 100.5, 1e-9);
  EXPECT_FALSE(camera.Project(0, -1, 0).has_value());  // behind
  EXPECT_FALSE(camera.GroundAt(100, 40).has_value());  // above the horizon
}

TEST(PinholeCamera, GroundAtInvertsProject) {
  CameraPose pose;
  pose.yaw_deg = 7;
  pose.roll_deg = -3;
  pose.lateral_offset_m = 0.1;
  pose.forward_m = 12;
  const PinholeCamera camera(pose, {640, 360});
  for (double x : {-0.5, 0.0, 0.7})
    for (double y : {13.5, 16.0, 24.0}) {
      const auto pixel = camera.Project(x, y, 0);
      ASSERT_TRUE(pixel.has_value());
      const auto ground = camera.GroundAt(pixel->x, pixel->y);
      ASSERT_TRUE(ground.has_value());
      EXPECT_NEAR(ground->x, x, 1e-9);
      EXPECT_NEAR(ground->y, y, 1e-9);
    }
}

TEST(PinholeCamera, ExplicitIntrinsics) {
  CameraPose pose;
  pose.pitch_deg = 90;
  pose.focal_px = 400;
  pose.principal_x = 300;
  pose.principal_y = 200;
  const PinholeCamera camera(pose, {640, 480});
  const auto p = camera.Project(0.25, 0, 0);  // 0.25 m at 1 m depth
  EXPECT_NEAR(p->x, 300 + 100, 1e-9);
  EXPECT_NEAR(p->y, 200, 1e-9);
  EXPECT_DOUBLE_EQ(camera.focal_px(), 400);
}

TEST(PinholeCamera, ARadialLensMovesPointsAsItsFormula) {
  // Looking straight down from 1 m, fx 50.5 (as above), k1 = -0.2, k2 = 0.04:
  // 0.5 m right is at normalized radius 0.5, seen at 0.5 * (1 - 0.2 * 0.25 +
  // 0.04 * 0.0625) = 0.47625; (0.5, 0.5) at r^2 = 0.5 scales by 0.91.
  CameraPose pose;
  pose.pitch_deg = 90.0;
  pose.hfov_deg = 90.0;
  pose.k1 = -0.2;
  pose.k2 = 0.04;
  const PinholeCamera camera(pose, {101, 101});
  EXPECT_NEAR(camera.Project(0, 0, 0)->x, 50, 1e-9);
  EXPECT_NEAR(camera.Project(0.5, 0, 0)->x, 50 + 50.5 * 0.47625, 1e-9);
  const auto corner = camera.Project(0.5, 0.5, 0);
  EXPECT_NEAR(corner->x, 50 + 50.5 * 0.5 * 0.91, 1e-9);
  EXPECT_NEAR(corner->y, 50 - 50.5 * 0.5 * 0.91, 1e-9);
  // A straight row is seen bent towards the centre at its ends (barrel).
  const double middle = camera.Project(0.5, 0, 0)->x, end = camera.Project(0.5, 0.5, 0)->x;
  EXPECT_GT(middle - end, 1.0);
}

TEST(PinholeCamera, NothingIsSeenBeyondTheLensField) {
  // k1 = -0.2 alone: r (1 - 0.2 r^2) grows until r^2 = 1 / 0.6 (r = 1.29);
  // further out the formula folds back (at r = 3 it gives -2.4, a point
  // mirrored into the view), so such points are not seen at all.
  CameraPose pose;
  pose.pitch_deg = 90.0;
  pose.hfov_deg = 90.0;
  pose.k1 = -0.2;
  const PinholeCamera camera(pose, {101, 101});
  const auto inside = camera.Project(1.25, 0, 0);
  ASSERT_TRUE(inside.has_value());
  EXPECT_NEAR(inside->x, 50 + 50.5 * 1.25 * (1 - 0.2 * 1.25 * 1.25), 1e-9);
  EXPECT_FALSE(camera.Project(1.3, 0, 0).has_value());
  EXPECT_FALSE(camera.Project(3.0, 0, 0).has_value());
  EXPECT_FALSE(camera.Project(0, 1e9, 0).has_value());  // no overflow into a pixel
}

TEST(PinholeCamera, TheStrongestBarrelInViewKeepsTheCornersInTheField) {
  // 101 x 101, hfov 90: f = 50.5, corners at r^2 = 2 (50 / 50.5)^2 = 1.9606;
  // |k1| <= 4 / (27 * 1.9606) = 0.07556.
  CameraPose pose;
  pose.pitch_deg = 60.0;
  pose.hfov_deg = 90.0;
  const double strongest = StrongestBarrelInView(pose, {101, 101});
  EXPECT_NEAR(strongest, -4.0 / (27.0 * 2 * (50 / 50.5) * (50 / 50.5)), 1e-12);
  // Just inside, the corner's ray goes out and comes back to the corner.
  pose.k1 = 0.99 * strongest;
  const PinholeCamera inside(pose, {101, 101});
  const auto ground = inside.GroundAt(100, 100);
  ASSERT_TRUE(ground.has_value());
  const auto pixel = inside.Project(ground->x, ground->y, 0);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x, 100, 1e-6);
  EXPECT_NEAR(pixel->y, 100, 1e-6);
  // Past it, the corner is beyond the largest radius the lens shows: no ray
  // through it comes back.
  pose.k1 = 1.2 * strongest;
  const PinholeCamera outside(pose, {101, 101});
  const auto far = outside.GroundAt(100, 100);
  const auto back = far ? outside.Project(far->x, far->y, 0) : std::nullopt;
  EXPECT_FALSE(back && std::abs(back->x - 100) < 1e-3 && std::abs(back->y - 100) < 1e-3);
}

TEST(PinholeCamera, GroundAtInvertsADistortedProject) {
  CameraPose pose;
  pose.pitch_deg = 30;
  pose.yaw_deg = 4;
  pose.hfov_deg = 100;  // a wide lens: the image's corners at normalized radius 1.4
  pose.k1 = -0.25;
  pose.k2 = 0.05;
  const PinholeCamera camera(pose, {640, 360});
  for (double u : {0.0, 150.0, 319.5, 639.0})
    for (double v : {200.0, 300.0, 359.0}) {
      const auto ground = camera.GroundAt(u, v);
      ASSERT_TRUE(ground.has_value()) << u << " " << v;
      const auto pixel = camera.Project(ground->x, ground->y, 0);
      EXPECT_NEAR(pixel->x, u, 1e-6);
      EXPECT_NEAR(pixel->y, v, 1e-6);
    }
}

TEST(PinholeCamera, YawTurnsTheViewRight) {
  // Turned right, the camera sees a point straight ahead of its position left of centre.
  CameraPose pose;
  pose.yaw_deg = 10;
  const PinholeCamera camera(pose, {640, 360});
  EXPECT_LT(camera.Project(0, 10, 0)->x, 319.5);
}

}  // namespace
}  // namespace agronav

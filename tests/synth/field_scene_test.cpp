#include "agronav/field_scene.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "agronav/classes.hpp"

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
  const PinholeCamera camera(pose, {640, 360});
  for (double x : {-0.5, 0.0, 0.7})
    for (double y : {1.5, 4.0, 12.0}) {
      const auto pixel = camera.Project(x, y, 0);
      ASSERT_TRUE(pixel.has_value());
      const auto ground = camera.GroundAt(pixel->x, pixel->y);
      ASSERT_TRUE(ground.has_value());
      EXPECT_NEAR(ground->x, x, 1e-9);
      EXPECT_NEAR(ground->y, y, 1e-9);
    }
}

TEST(RenderFieldScene, RowLinesRunThroughCropPixels) {
  FieldScene scene;
  const RenderedField field = RenderFieldScene(scene);
  ASSERT_GE(field.row_lines.size(), 2u);
  // Sample the lane's two rows in the lower half: mostly crop under the line.
  for (const Line& row : {field.left_row, field.right_row}) {
    int crop = 0, samples = 0;
    for (int y = scene.size.height / 2; y < scene.size.height; y += 4) {
      const double x = row.p1.x + (y - row.p1.y) * (row.p2.x - row.p1.x) / (row.p2.y - row.p1.y);
      if (x < 0 || x >= scene.size.width) continue;
      ++samples;
      crop += field.labels.at<std::uint8_t>(y, static_cast<int>(std::lround(x))) == agroscapes::kCrop;
    }
    ASSERT_GT(samples, 10);
    EXPECT_GT(crop, 0.8 * samples);
  }
  // Halfway between the two rows, at the bottom, lies soil.
  const int y = scene.size.height - 5;
  const double mid = 0.5 * (field.left_row.p2.x + field.right_row.p2.x);
  EXPECT_EQ(field.labels.at<std::uint8_t>(y, static_cast<int>(mid)), agroscapes::kSoil);
}

TEST(RenderFieldScene, SameSeedSameImage) {
  FieldScene scene;
  scene.seed = 42;
  const RenderedField a = RenderFieldScene(scene), b = RenderFieldScene(scene);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
  scene.seed = 43;
  EXPECT_GT(cv::norm(a.image, RenderFieldScene(scene).image, cv::NORM_L1), 0);
}

}  // namespace
}  // namespace agronav

// A procedural crop field seen by a pinhole camera, with exact ground truth.
//
// World frame: X to the right of the lane, Y forward along the rows, Z up;
// the lane centre is X = 0 and crop-row centres lie at X = (k + 1/2) * spacing.
// The camera sits at (lateral_offset_m, forward_m, height_m), turned by yaw (> 0:
// towards +X) and pitched down by pitch. Every pixel is ray-cast onto the
// ground, so masks and lines are exact, not drawn approximations.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/geometry.hpp"

namespace agronav {

struct CameraPose {
  double height_m = 1.0;
  double pitch_deg = 35.0;  // down from the horizon; 90 looks straight down
  double yaw_deg = 0.0;
  double roll_deg = 0.0;
  double lateral_offset_m = 0.0;
  double forward_m = 0.0;  // position along the rows
  double hfov_deg = 70.0;
};

struct FieldLayout {
  double row_spacing_m = 0.45;   // between neighbouring row centres
  double canopy_width_m = 0.16;  // mean width of a row's foliage
  double plant_spacing_m = 0.12; // along the row
};

struct FieldScene {
  CameraPose camera;
  FieldLayout field;
  ImageSize size{640, 360};
  std::uint32_t seed = 1;
};

class PinholeCamera {
 public:
  PinholeCamera(const CameraPose& pose, ImageSize size);
  // Pixel of a world point, or nothing when it is behind the camera.
  std::optional<Point> Project(double x, double y, double z) const;
  // Ground point (X, Y) seen at pixel (u, v), or nothing above the horizon.
  std::optional<Point> GroundAt(double u, double v) const;
  // The image line of the ground line X = x (border to border).
  std::optional<Line> GroundLineX(double x, ImageSize size) const;

 private:
  double fx_, cx_, cy_;
  double pos_[3];
  double right_[3], down_[3], forward_[3];
};

struct RenderedField {
  cv::Mat image;   // BGR
  cv::Mat labels;  // Agroscapes class indices (soil, crop, sky)
  std::vector<Line> row_lines;  // every visible crop-row centre line
  Line left_row, right_row;     // the two rows that bound the camera's lane
};

RenderedField RenderFieldScene(const FieldScene& scene);

// The demo's input: a still frame and a short video of a camera drifting and
// turning along a lane, written into `dir` (created).
struct DemoInputs {
  std::string image;
  std::string video;
};
DemoInputs WriteDemoInputs(const std::string& dir, int frames, ImageSize size);

}  // namespace agronav

// Internal: people, vehicles, buildings and fences as projected 3-D shapes.
#pragma once

#include <opencv2/core.hpp>

#include "agronav/tools/synth.hpp"

namespace agronav::synth {

// Draws the scene's objects over the ground and sky, far to near, into the
// image and the class mask.
void DrawObjects(const FieldScene& scene, const PinholeCamera& camera, cv::Mat& image, cv::Mat& labels);

}  // namespace agronav::synth

// The classical crop-row detector on the true crop masks of rendered fields
// (the synthetic generator as its fixture, hence here among the tools' tests).
#include <cmath>

#include <gtest/gtest.h>

#include "agronav/classes.hpp"
#include "agronav/classical.hpp"
#include "agronav/lane.hpp"
#include "agronav/tools/synth.hpp"

namespace agronav {
namespace {

// Mean horizontal distance between two lines over the lower half of the image.
double LowerHalfDistance(const Line& a, const Line& b, ImageSize size) {
  double sum = 0;
  int n = 0;
  for (int y = size.height / 2; y < size.height; y += 2, ++n) sum += std::abs(*XAtRow(a, y) - *XAtRow(b, y));
  return sum / n;
}

double NearestDistance(const Line& truth, const std::vector<ScoredLine>& found, ImageSize size) {
  double best = 1e9;
  for (const ScoredLine& l : found) best = std::min(best, LowerHalfDistance(truth, l.line, size));
  return best;
}

// The true crop mask of rendered fields of several poses: the detector must
// recover the two rows around the camera to within 2% of the width.
TEST(DetectCropRows, RecoversTheLaneRowsOfRenderedFields) {
  struct Pose { double offset, yaw, pitch; };
  for (const Pose pose : {Pose{0, 0, 35}, Pose{0.08, 4, 30}, Pose{-0.1, -6, 40}, Pose{0.05, 2, 60}}) {
    FieldScene scene;
    scene.camera.lateral_offset_m = pose.offset;
    scene.camera.yaw_deg = pose.yaw;
    scene.camera.pitch_deg = pose.pitch;
    const RenderedField field = RenderFieldScene(scene);
    std::vector<ScoredLine> truth;
    for (const Line& l : field.truth.row_lines) truth.push_back({l, 1.0, {}});
    const LaneEstimate lane = EstimateLane(truth, scene.size, {});  // the two rows around the camera
    ASSERT_EQ(lane.status, LaneStatus::kOk);
    const std::vector<ScoredLine> rows = DetectCropRows(field.labels == agroscapes::kCrop, {});
    SCOPED_TRACE(testing::Message() << "offset " << pose.offset << " yaw " << pose.yaw << " pitch " << pose.pitch);
    ASSERT_GE(rows.size(), 2u);
    EXPECT_LT(NearestDistance(lane.lane->left, rows, scene.size), 0.02 * scene.size.width);
    EXPECT_LT(NearestDistance(lane.lane->right, rows, scene.size), 0.02 * scene.size.width);
    for (size_t i = 1; i < rows.size(); ++i) EXPECT_LE(rows[i].score, rows[i - 1].score);
  }
}

}  // namespace
}  // namespace agronav

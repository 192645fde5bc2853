// The pipeline's horizon rule and its reading of the ground's structure, on a
// rendered field of bare ridges whose lane is known exactly.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "agronav/pipeline.hpp"
#include "agronav/results.hpp"
#include "agronav/structure_rows.hpp"
#include "agronav/tools/synth.hpp"

namespace agronav {
namespace {

// Bare ridges before emergence, seen from a tractor under an overcast sky:
// nothing green, the horizon in view.
FieldScene BareRidgesScene() {
  FieldScene scene;
  scene.size = {640, 360};
  scene.field.kind = FieldKind::kRidges;
  scene.field.row_spacing_m = 0.75;
  scene.field.ridge_height_m = 0.18;
  scene.field.growth = 0;
  scene.field.weed_density = 0;
  scene.field.stone_density = 0.02;
  scene.look.cloud_cover = 1;
  scene.look.tree_line = false;
  scene.camera.height_m = 1.8;
  scene.camera.pitch_deg = 14;
  scene.camera.hfov_deg = 70;
  scene.camera.lateral_offset_m = 0.06;
  scene.camera.yaw_deg = 2;
  return scene;
}

RenderedField BareRidges() { return RenderFieldScene(BareRidgesScene()); }

PipelineOptions Classical() {
  PipelineOptions o;
  o.method = Method::kClassical;
  return o;
}

TEST(PipelineStructure, BareRidgesGiveTheirLaneFromTheStructure) {
  const RenderedField field = BareRidges();
  ASSERT_TRUE(field.truth.lane_visible);
  const FrameResult r = Pipeline(Classical()).Process(field.image);
  ASSERT_TRUE(r.horizon);  // the classical sky
  ASSERT_EQ(r.lane.status, LaneStatus::kOk) << r.lane.reason;
  EXPECT_EQ(r.line_source, "structure");
  EXPECT_EQ(r.line_kind, "row");
  // The truth's lane is bounded by the two crests beside the bottom centre;
  // so is the one found: the same offset within a tenth of a row's spacing
  // at the bottom (about 0.012 of the width here).
  EXPECT_NEAR(r.lane.steering->offset, field.truth.image_lane.steering->offset, 0.015);
  EXPECT_NEAR(r.lane.steering->heading_deg, field.truth.image_lane.steering->heading_deg, 2.0);
  // Rows run to the horizon's vanishing point, not past it, and are not bent
  // along a vegetation that is not there.
  for (const ScoredLine& l : r.lines) EXPECT_TRUE(l.points.empty());

  const nlohmann::json record = nlohmann::json::parse(ResultRecordJson("ridges.jpg", 0, r));
  EXPECT_EQ(record["line_source"], "structure");
  ASSERT_TRUE(record["horizon"].is_object());
  EXPECT_NEAR(record["horizon"]["y1"].get<double>(), r.horizon->p1.y, 0.01);
}

// Seedlings on the crests: the vegetation gives rows too. Where the ground
// is bare enough (max_vegetation_share_first) its structure is read first,
// the green lines only as the fallback; above it, the other way round.
TEST(PipelineStructure, OnBareGroundTheStructureIsReadBeforeTheGreen) {
  FieldScene scene = BareRidgesScene();
  scene.field.canopy_width_m = 0.14;
  scene.field.growth = 0.6;
  scene.field.look = CropLook::kDense;
  scene.field.plant_spacing_m = 0.06;
  scene.camera.yaw_deg = 0;
  const RenderedField field = RenderFieldScene(scene);
  PipelineOptions off = Classical();
  off.structure_rows.enabled = false;
  const FrameResult green = Pipeline(off).Process(field.image);
  ASSERT_EQ(green.lane.status, LaneStatus::kOk) << "the seedlings alone give a lane: " << green.lane.reason;
  ASSERT_TRUE(green.horizon);
  const double share = VegetationShareBelow(green.labels, *green.horizon);
  ASSERT_GT(share, 0.03);  // greener than the default's bound for reading the structure first ...
  ASSERT_LE(share, 0.1);   // ... and within this test's
  EXPECT_EQ(green.line_source, "vegetation");
  EXPECT_EQ(Pipeline(Classical()).Process(field.image).line_source, "vegetation");
  PipelineOptions first = Classical();
  first.structure_rows.max_vegetation_share_first = 0.1;
  const FrameResult r = Pipeline(first).Process(field.image);
  ASSERT_EQ(r.lane.status, LaneStatus::kOk) << r.lane.reason;
  EXPECT_EQ(r.line_source, "structure");
  EXPECT_NEAR(r.lane.steering->offset, field.truth.image_lane.steering->offset, 0.015);
}

TEST(PipelineStructure, WithoutTheStructureReadingBareRidgesHaveNoLane) {
  PipelineOptions o = Classical();
  o.structure_rows.enabled = false;
  const FrameResult r = Pipeline(o).Process(BareRidges().image);
  EXPECT_NE(r.lane.status, LaneStatus::kOk);
  EXPECT_EQ(r.line_source, "vegetation");
}

TEST(PipelineStructure, NoLineIsKeptAboveTheHorizon) {
  const RenderedField field = BareRidges();
  const FrameResult r = Pipeline(Classical()).Process(field.image);
  ASSERT_TRUE(r.horizon);
  for (const ScoredLine& l : r.lines) {
    const Point& low = l.line.p1.y >= l.line.p2.y ? l.line.p1 : l.line.p2;
    const double h = HorizonRowAt(*r.horizon, low.x);
    EXPECT_GT(low.y, h + 0.25 * (359 - h) - 1e-6);
  }
}

}  // namespace
}  // namespace agronav

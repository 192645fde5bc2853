// The default model committed under models/ still loads by default and still
// steers on real CRDLD frames through the whole default pipeline, as its card
// measures it (`scripts/evaluate_navigation.sh`).
#include <gtest/gtest.h>

#include "agronav/fused_model.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/evaluation.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

EvalOutput Quiet() {
  EvalOutput output;
  output.output_dir = test::ScratchDir();
  output.worst_cases = 0;
  output.show_progress = false;
  return output;
}

TEST(ShippedModel, TheDefaultFusedModelSteersOnRealFrames) {
  const PipelineOptions defaults;
  ASSERT_EQ(defaults.method, Method::kFused);
  EXPECT_EQ(FusedModel::Load(DefaultModelPath())->info().default_line_kind, "row");
  const Pipeline pipeline(defaults);
  const auto predictor = PipelineLinePredictor(pipeline);
  const auto data = OpenLineDataset({"crdld", test::SharedData("crdld-train"), "val"});
  const LineEvalReport lines = EvaluateLines(*data, *predictor, EaOptions{}, Quiet());
  // The card: mean F 0.804 (classical 0.466, the row-line model 0.776).
  EXPECT_GT(lines.metrics.mean_f, 0.78) << "P " << lines.metrics.mean_precision << " R " << lines.metrics.mean_recall;
  const CenterlineEvalReport lane = EvaluateCenterline(*data, *predictor, defaults.lane, Quiet());
  // The card: median offset 0.0104 W on 90 of the 112 true lanes (classical 0.053 W on 67).
  EXPECT_LT(lane.offset.median, 0.015);
  EXPECT_GE(lane.both, 85);

  // fused_threshold governs the fused model's decoding (not line_threshold).
  PipelineOptions strict = defaults;
  strict.fused_threshold = 0.95;
  strict.line_threshold = 0.01;
  const Pipeline strict_pipeline(strict);
  const auto strict_predictor = PipelineLinePredictor(strict_pipeline);
  EXPECT_LT(EvaluateLines(*data, *strict_predictor, EaOptions{}, Quiet()).predicted_lines, lines.predicted_lines / 2);
}

// A cab view with the horizon in sight, unlike any real row set here: the
// row map finds only the horizon, so the lane comes from the boundary map of
// the same pass, unless the user named the kind.
TEST(ShippedModel, WhereRowsGiveNoLaneTheBoundariesOfTheSamePassDo) {
  FieldScene scene;
  scene.size = {640, 360};
  scene.seed = 7;
  scene.camera.pitch_deg = 14;  // as `agronav demo` renders it
  const RenderedField field = RenderFieldScene(scene);
  const FrameResult chosen = Pipeline(PipelineOptions{}).Process(field.image);
  ASSERT_EQ(chosen.lane.status, LaneStatus::kOk) << chosen.lane.reason;
  EXPECT_EQ(chosen.line_kind, "boundary");
  ASSERT_TRUE(field.truth.image_lane.steering.has_value());
  EXPECT_LT(std::abs(chosen.lane.steering->offset - field.truth.image_lane.steering->offset), 0.03);
  PipelineOptions rows;
  rows.line_kind = "row";
  const FrameResult named = Pipeline(rows).Process(field.image);
  EXPECT_EQ(named.line_kind, "row");
  EXPECT_EQ(named.lane.status, LaneStatus::kNoLane);
}

}  // namespace
}  // namespace agronav

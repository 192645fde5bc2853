// The default model committed under models/ still loads by default and still
// steers on real CRDLD frames through the whole default pipeline, as its card
// measures it (`scripts/evaluate_navigation.sh`).
#include <cmath>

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
  // The card (models/nav-fused-mobilenetv3-small-os16-hough-context.md): mean F 0.854 (classical 0.466, the
  // row-line model 0.776).
  EXPECT_GT(lines.metrics.mean_f, 0.78) << "P " << lines.metrics.mean_precision << " R " << lines.metrics.mean_recall;
  const CenterlineEvalReport lane = EvaluateCenterline(*data, *predictor, defaults.lane, Quiet());
  // The card: median offset 0.0125 W on 105 of the 112 true lanes (classical 0.053 W on 67).
  EXPECT_LT(lane.offset.median, 0.015);
  EXPECT_GE(lane.both, 100);

  // fused_threshold governs the fused model's decoding (not line_threshold).
  PipelineOptions strict = defaults;
  strict.fused_threshold = 0.95;
  strict.fused_fallback_threshold = 0;  // no second reading
  strict.line_threshold = 0.01;
  const Pipeline strict_pipeline(strict);
  const auto strict_predictor = PipelineLinePredictor(strict_pipeline);
  EXPECT_LT(EvaluateLines(*data, *strict_predictor, EaOptions{}, Quiet()).predicted_lines, lines.predicted_lines / 2);
}

// A cab view with the horizon in sight (as `agronav demo` renders it), where
// the model is less sure of its lines: read at a strict threshold, neither
// map gives a lane in the demo's first frames; the second reading at
// fused_fallback_threshold gives one in most, near the true lane. (The
// default's fused_threshold 0.2 finds the lane in 5 of the 8 already; the
// os16 model before it in none, which is why the second reading exists.)
// The demo's first frames (demo_inputs.cpp): a cab's view, the horizon in sight.
RenderedField DemoCabFrame(int i) {
  FieldScene scene;
  scene.size = {640, 360};
  scene.seed = 7;
  scene.camera.pitch_deg = 14;
  const double phase = 6.283185307179586 * i / 40;
  scene.camera.forward_m = 0.05 * i;
  scene.camera.lateral_offset_m = 0.08 * std::sin(phase);
  scene.camera.yaw_deg = 5.0 * std::sin(phase + 1.0);
  return RenderFieldScene(scene);
}

TEST(ShippedModel, ASecondReadingOfTheMapsFindsTheCabViewsLane) {
  PipelineOptions strict;
  strict.fused_threshold = 0.5;
  strict.structure_rows.enabled = false;  // the maps' readings alone
  PipelineOptions once = strict;
  once.fused_fallback_threshold = 0;
  const Pipeline single(once), twice(strict);
  int lanes_once = 0, lanes_twice = 0;
  constexpr int kFrames = 8;
  for (int i = 0; i < kFrames; ++i) {
    const RenderedField field = DemoCabFrame(i);
    lanes_once += single.Process(field.image).lane.status == LaneStatus::kOk;
    const FrameResult read_twice = twice.Process(field.image);
    if (read_twice.lane.status != LaneStatus::kOk) continue;
    ++lanes_twice;
    if (const auto& truth = field.truth.image_lane.steering) {  // the boundaries as `run` would read them
      EXPECT_LT(std::abs(read_twice.lane.steering->offset - truth->offset), 0.03) << i;
    }
  }
  // Measured: 0 of 8 read once at 0.5, 5 of 8 read twice; the tracker
  // coasts through the others.
  EXPECT_LE(lanes_once, 1);
  EXPECT_GE(lanes_twice, 4);
}

// Where the maps give no lane at all (read once, strictly) but the rows are
// green, the ground's structure is not read: its lit strips are the soil
// between the rows, and a lane read from them is half a row off (seen here:
// 0.137 of the width in one of these frames before the rule).
TEST(ShippedModel, TheStructureIsNotReadWhereTheRowsAreGreen) {
  PipelineOptions strict;
  strict.fused_threshold = 0.5;
  strict.fused_fallback_threshold = 0;
  const Pipeline pipeline(strict);
  for (int i = 0; i < 8; ++i) {
    const FrameResult r = pipeline.Process(DemoCabFrame(i).image);
    ASSERT_TRUE(r.horizon) << i;
    EXPECT_NE(r.line_source, "structure") << i;
  }
}

}  // namespace
}  // namespace agronav

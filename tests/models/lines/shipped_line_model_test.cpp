// The line model committed under models/ still loads and still finds the
// crop rows of real CRDLD frames through the whole pipeline (overlay, DHT,
// decoding), as `agronav eval lines` scores it.
#include <gtest/gtest.h>

#include "agronav/line_detector.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/evaluation.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

TEST(ShippedModel, LinesCrdldRowsFindsTheRowsOfRealFrames) {
  PipelineOptions options;
  options.method = Method::kClassical;  // the line model behind the classical overlay, as its card measures it
  options.line_model = std::string(AGRONAV_SOURCE_DIR) + "/models/lines-crdld-rows-mobilenetv2.agronav";
  const auto detector = LearnedLineDetector::Load(options.line_model);
  EXPECT_EQ(detector->info().line_kind, "row");
  EXPECT_EQ(detector->info().input_kind, "overlay");
  const Pipeline pipeline(options);
  const auto predictor = PipelineLinePredictor(pipeline);
  const auto data = OpenLineDataset({"crdld", test::SharedData("crdld-train"), "val"});
  EvalOutput output;
  output.output_dir = test::ScratchDir();
  output.worst_cases = 0;
  output.show_progress = false;
  const LineEvalReport r = EvaluateLines(*data, *predictor, EaOptions{}, output);
  // The card reports mean F 0.768 here; the classical rows score 0.466.
  EXPECT_GT(r.metrics.mean_f, 0.7) << "P " << r.metrics.mean_precision << " R " << r.metrics.mean_recall;
}

}  // namespace
}  // namespace agronav

// Evaluation runs: a predictor over a data set, the paper's metrics, and the
// files a person reads afterwards. Each Evaluate* writes into `output_dir`:
//   metrics.json      every number below
//   per_image.csv     one row per image
//   worst/*.jpg       the worst images: prediction against ground truth
//   report.html       all of it on one self-contained page (html_report.hpp)
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/pipeline.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/metrics.hpp"

namespace agronav {

// What a method or a predictions file says about one image.
struct LinePrediction {
  std::vector<Line> lines;
  std::optional<Steering> steering;  // the lane, when one was found
};

// Not thread-safe: one evaluation at a time per predictor.
class LinePredictor {
 public:
  virtual ~LinePredictor() = default;
  virtual LinePrediction Predict(const LineSample& sample) = 0;
};

// Runs the pipeline on each image.
std::unique_ptr<LinePredictor> PipelineLinePredictor(const Pipeline& pipeline);
// Looks each image up in a results.jsonl (by path, then by file stem); an
// image without a record predicts nothing.
std::unique_ptr<LinePredictor> JsonlLinePredictor(const std::string& path);

// Not thread-safe: one evaluation at a time per predictor.
class SegPredictor {
 public:
  virtual ~SegPredictor() = default;
  virtual ClassSet classes() const = 0;
  virtual cv::Mat Predict(const SegSample& sample) = 0;
};

std::unique_ptr<SegPredictor> PipelineSegPredictor(const Pipeline& pipeline);
// Label PNGs named <stem>.png in `dir`, in class set `classes`.
std::unique_ptr<SegPredictor> DirectorySegPredictor(const std::string& dir, ClassSet classes);

struct EvalOutput {
  std::string output_dir = "agronav-eval";
  int worst_cases = 6;
  bool show_progress = true;
  std::string description;  // what was evaluated (method, model), for the report
};

struct LineEvalReport {
  LineMetrics metrics;
  long long images = 0, predicted_lines = 0, true_lines = 0;
};
LineEvalReport EvaluateLines(const LineDataset& data, LinePredictor& predictor, const EaOptions& options,
                             const EvalOutput& output);

// Segmentation is scored in the vegetation-vs-rest space (every data set has
// it) or in the adaptation classes.
enum class SegSpace { kVegetation, kAdaptation };
SegSpace ParseSegSpace(const std::string& name);

struct SegEvalReport {
  std::vector<std::string> class_names;
  std::vector<double> iou;
  double mean_iou = 0;
  double pixel_accuracy = 0;
  long long images = 0;
};
SegEvalReport EvaluateSegmentation(const SegDataset& data, SegPredictor& predictor, SegSpace space,
                                   const EvalOutput& output);

struct CenterlineEvalReport {
  Summary offset_px, offset, heading_deg;  // over images where both have a lane
  long long images = 0, true_lanes = 0, predicted_lanes = 0, both = 0;
};
// The truth is the data set's centerline where it has one (synthetic sets),
// else the lane its lines define (EstimateLane on rows or boundaries).
CenterlineEvalReport EvaluateCenterline(const LineDataset& data, LinePredictor& predictor, const LaneOptions& lane,
                                        const EvalOutput& output);

}  // namespace agronav

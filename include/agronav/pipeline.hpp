// The navigation pipeline on one frame: segmentation -> overlay -> lines ->
// lane boundaries -> centerline -> steering.
//
//   agronav::Pipeline pipeline(agronav::LoadPipelineOptions("configs/run.yaml"));
//   agronav::FrameResult r = pipeline.Process(frame_bgr);
//   if (r.lane.status == agronav::LaneStatus::kOk) steer(r.lane.steering->offset);
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/classical.hpp"
#include "agronav/geometry.hpp"
#include "agronav/lane.hpp"
#include "agronav/precision.hpp"

namespace agronav {

enum class Method { kClassical, kLearned };
std::string ToString(Method method);
Method ParseMethod(const std::string& name);  // throws ConfigError

class LearnedSegmenter;
class LearnedLineDetector;

struct PipelineOptions {
  // classical: excess-green segmentation; learned: the network in seg_model.
  Method method = Method::kClassical;
  std::string seg_model;   // model file for method learned (agronav train seg)
  int seg_input_width = 640;  // the width the network sees
  // Lines: a Deep Hough Transform model (agronav train lines) on the overlay
  // (or the raw frame, as the model records); without one, crop rows found
  // on the vegetation mask.
  std::string line_model;
  double line_threshold = 0.1;  // probability threshold of its Hough map
  int max_lines = 0;            // keep the best-scoring lines; 0 = all
  Precision precision = Precision::kFloat32;  // of both networks (precision.hpp)
  // Frames wider than this are analysed at this width (aspect kept); results
  // are always reported in the input frame's pixels.
  int analysis_width = 640;
  ExcessGreenOptions excess_green;
  RowDetectorOptions rows;
  LaneOptions lane;

  void Validate() const;
};

// Reads options from YAML (keys as the struct fields, nested per component).
// Unknown keys and wrong types throw ConfigError naming the file and the key.
PipelineOptions LoadPipelineOptions(const std::string& path);

struct StageTiming {
  double segmentation_ms = 0;
  double lines_ms = 0;
  double total_ms = 0;
};

struct FrameResult {
  ImageSize size;
  cv::Mat labels;    // adaptation-set class indices, CV_8UC1, frame size
  cv::Mat overlay;   // frame and colour mask blended (the line detector's input)
  std::string line_kind;  // "row" (crop-row centre lines) or "boundary" (crop/soil)
  std::vector<ScoredLine> lines;
  LaneEstimate lane;
  StageTiming timing;
};

class Pipeline {
 public:
  // Validates the options; throws ConfigError.
  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  Pipeline(Pipeline&&) noexcept;

  // Processes one 8-bit BGR frame of any size.
  FrameResult Process(const cv::Mat& bgr) const;

  // The overlay of a frame (its size) with this pipeline's segmenter: what
  // a line model trained on overlays sees.
  cv::Mat OverlayOf(const cv::Mat& bgr) const;

  const PipelineOptions& options() const { return options_; }

 private:
  struct Segmentation;
  Segmentation Segment(const cv::Mat& bgr) const;

  PipelineOptions options_;
  std::shared_ptr<const LearnedSegmenter> segmenter_;
  std::shared_ptr<const LearnedLineDetector> line_detector_;
};

}  // namespace agronav

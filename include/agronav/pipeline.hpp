// The navigation pipeline on one frame: segmentation -> overlay -> lines ->
// lane boundaries -> centerline -> steering.
//
//   agronav::Pipeline pipeline(agronav::LoadPipelineOptions("configs/run.yaml"));
//   agronav::FrameResult r = pipeline.Process(frame_bgr);
//   if (r.lane.status == agronav::LaneStatus::kOk) steer(r.lane.steering->offset);
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/classical.hpp"
#include "agronav/geometry.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/lane.hpp"
#include "agronav/precision.hpp"
#include "agronav/row_curve.hpp"
#include "agronav/horizon.hpp"
#include "agronav/structure_rows.hpp"
#include "agronav/vanishing_point.hpp"

namespace agronav {

// fused: one network for the segmentation and the lines (`model`);
// learned: the segmentation network in seg_model, then the lines
// on its overlay (the paper's two-network reference); classical: excess-green
// segmentation, then the lines on its mask or overlay (the baseline). The
// default is fused, with the shipped model (docs/results.md, "The fused
// network").
enum class Method { kFused, kLearned, kClassical };
std::string ToString(Method method);          // "fused" | "learned" | "classical"
Method ParseMethod(const std::string& name);  // throws ConfigError

class FusedModel;
struct FusedAnalysis;
class LearnedSegmenter;
class LearnedLineDetector;

// The fused model when none is named: $AGRONAV_MODEL if set, else
// models/nav-fused-mobilenetv3-small-os16-hough-context.agronav beside the program (build/bin/../../models,
// bin/../share/agronav/models) or under the working directory. Throws
// ConfigError naming the places looked at when none has it.
std::string DefaultModelPath();

struct PipelineOptions {
  Method method = Method::kFused;
  std::string model;  // fused model file (agronav train fused); empty: DefaultModelPath()
  // Which of the fused model's lines bound the lane: row (crop-row centres)
  // or boundary (crop / ground edges); empty: the model's default kind, and
  // the other kind of the same pass where the default gives no lane.
  std::string line_kind;
  // The frames are ready overlays (a segmentation of the user's own, or the
  // paper's published overlays): no segmentation, only the lines (line_model,
  // which must be trained on overlays, else crop rows voted on the overlay's
  // excess green) and the lane.
  bool overlay_input = false;
  std::string seg_model;   // model file for method learned (agronav train seg)
  int seg_input_width = 640;  // the width the network sees
  // Lines of methods learned and classical: a Deep Hough Transform model
  // (agronav train lines) on the overlay (or the raw frame, as the model
  // records); without one, crop rows found on the vegetation mask.
  std::string line_model;
  double line_threshold = 0.1;   // probability threshold of a line model's Hough map (Agronav's)
  double fused_threshold = 0.2;  // of the fused model's maps (chosen on tuning data: docs/results.md)
  // Where neither kind gives a lane at fused_threshold, the maps are read
  // again at this one (0: never): views the model is less sure of (a cab's,
  // the horizon in sight) still give their lane.
  double fused_fallback_threshold = 0.1;
  // The fused model's class probabilities filtered with the frame as guide
  // before the labels are taken (FusedModelOptions::mask_refinement);
  // nullopt: the labels of the resized scores.
  std::optional<MaskRefinement> mask_refinement = MaskRefinement{};
  int max_lines = 0;            // keep the best-scoring lines; 0 = all
  Precision precision = Precision::kFloat32;  // of the networks (precision.hpp)
  // Frames wider than this are analysed at this width (aspect kept); results
  // are always reported in the input frame's pixels.
  int analysis_width = 640;
  ExcessGreenOptions excess_green;
  RowDetectorOptions rows;
  // Learned lines (fused or line model) that disagree with the field's
  // vanishing point are dropped before the lane is chosen (the classical
  // rows vote under the same constraint already).
  VanishingPointOptions vanishing_point;
  // Where the frame's classes show the sky, lines that stay at or above
  // the horizon, or run along it, are dropped first (every method).
  HorizonOptions horizon;
  // Where the horizon is in view and the ground below it is bare, rows are
  // voted on the ground's structure (lit ridges, tracks: structure_rows.hpp):
  // first, with the method's own lines as the fallback, at most
  // max_vegetation_share_first green; as the fallback of the method's own
  // lines up to max_vegetation_share.
  StructureRowOptions structure_rows;
  // Row lines refined to the curves of their rows' pixels (row kinds with a
  // segmentation): each line gains a polyline, and the centerline and
  // steering follow the lane's two curves.
  RowCurveOptions curves;
  LaneOptions lane;

  // Whether the fused model runs: method fused on camera frames.
  bool RunsFusedModel() const { return method == Method::kFused && !overlay_input; }
  void Validate() const;
};

// Sets options.line_model. A line model given without naming the method
// (`method_named` false) runs behind the classical overlay where the method
// would be fused: the fused model has lines of its own. The one rule for the
// command line and the YAML.
void UseLineModel(PipelineOptions& options, const std::string& line_model, bool method_named);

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
  Method method = Method::kClassical;  // what ran
  cv::Mat labels;    // adaptation-set class indices, CV_8UC1, frame size (empty with overlay input)
  cv::Mat overlay;   // frame and colour mask blended (the line detector's input; the frame itself with overlay input)
  std::string line_kind;  // "row" (crop-row centre lines) or "boundary" (crop/soil)
  // What found the lines: "network" (fused model, line model), "vegetation"
  // (crop rows voted on the vegetation mask) or "structure" (rows voted on
  // the ground's lit structure: structure_rows.hpp).
  std::string line_source;
  std::optional<Line> horizon;  // in the frame's pixels, where the classes show the sky (horizon.hpp)
  std::vector<ScoredLine> lines;
  LaneEstimate lane;
  StageTiming timing;
};

// Thread-safe: Process may be called from several threads on one pipeline
// (its models' network passes then run one at a time: segmenter.hpp,
// line_detector.hpp, fused_model.hpp); a frame's result does not depend on
// other calls. For frames in parallel, one pipeline per thread: two
// pipelines give the same records as one, frame for frame.
class Pipeline {
 public:
  // Validates the options; throws ConfigError. A precision the CPU would
  // emulate runs as the one PrecisionThisCpuRuns picks (options().precision
  // says which; precision_notice() why, or "").
  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  Pipeline(Pipeline&&) noexcept;

  // Processes one 8-bit BGR frame of any size.
  FrameResult Process(const cv::Mat& bgr) const;

  // The overlay of a frame (its size) with this pipeline's segmenter: what
  // a line model trained on overlays sees.
  cv::Mat OverlayOf(const cv::Mat& bgr) const;

  const PipelineOptions& options() const { return options_; }
  const std::string& precision_notice() const { return precision_notice_; }

 private:
  struct Segmentation;
  Segmentation Segment(const cv::Mat& bgr) const;
  std::vector<ScoredLine> LinesOf(const cv::Mat& bgr, const Segmentation& seg, FrameResult& result) const;
  void LocateLane(const std::vector<ScoredLine>& found, ImageSize small, FrameResult& result) const;
  void ReadTheMapsAgain(const FusedAnalysis& analysis, ImageSize small, FrameResult& result) const;
  void ReadTheStructure(const cv::Mat& analysed, const Line& horizon, FrameResult& result) const;
  void FollowRowCurves(FrameResult& result) const;

  PipelineOptions options_;
  std::string precision_notice_;
  std::shared_ptr<const FusedModel> fused_;
  std::string fused_line_kind_;
  std::shared_ptr<const LearnedSegmenter> segmenter_;
  std::shared_ptr<const LearnedLineDetector> line_detector_;
};

}  // namespace agronav

#include "agronav/pipeline.hpp"

#include <chrono>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/overlay.hpp"
#include "agronav/segmenter.hpp"

namespace agronav {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::string ToString(Method method) { return method == Method::kClassical ? "classical" : "learned"; }

Method ParseMethod(const std::string& name) {
  if (name == "classical") return Method::kClassical;
  if (name == "learned") return Method::kLearned;
  throw ConfigError("method = '" + name + "': must be classical or learned");
}

void PipelineOptions::Validate() const {
  if (analysis_width < 64)
    throw ConfigError("analysis_width = " + std::to_string(analysis_width) + ": must be >= 64");
  if (method == Method::kLearned && seg_model.empty())
    throw ConfigError("method = learned needs seg_model (a file made by agronav train seg), e.g. --seg-model models/seg.agronav");
  if (seg_input_width < 32) throw ConfigError("seg_input_width = " + std::to_string(seg_input_width) + ": must be >= 32");
  if (!(line_threshold > 0 && line_threshold < 1))
    throw ConfigError("line_threshold = " + std::to_string(line_threshold) + ": must be in (0, 1)");
  if (max_lines < 0) throw ConfigError("max_lines = " + std::to_string(max_lines) + ": must be >= 0");
  excess_green.Validate();
  rows.Validate();
  lane.Validate();
}

Pipeline::Pipeline(PipelineOptions options) : options_(std::move(options)) {
  options_.Validate();
  if (options_.method == Method::kLearned) {
    SegmenterOptions seg;
    seg.input_width = options_.seg_input_width;
    seg.precision = options_.precision;
    segmenter_ = LearnedSegmenter::Load(options_.seg_model, seg);
  }
  if (!options_.line_model.empty()) {
    LineDetectorOptions lines;
    lines.decode.threshold = options_.line_threshold;
    lines.decode.max_lines = options_.max_lines;
    lines.precision = options_.precision;
    line_detector_ = LearnedLineDetector::Load(options_.line_model, lines);
  }
}

Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;

struct Pipeline::Segmentation {
  cv::Mat analysed;      // the frame at analysis width
  cv::Mat small_labels;  // adaptation classes at analysis width
  cv::Mat labels;        // at the frame's size
};

Pipeline::Segmentation Pipeline::Segment(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("pipeline input must be a non-empty 8-bit BGR image");
  Segmentation s;
  s.analysed = bgr;
  if (bgr.cols > options_.analysis_width) {
    const int height = std::max(1, static_cast<int>(std::lround(double(bgr.rows) * options_.analysis_width / bgr.cols)));
    cv::resize(bgr, s.analysed, cv::Size(options_.analysis_width, height), 0, 0, cv::INTER_AREA);
  }
  if (segmenter_) {
    s.small_labels = segmenter_->Segment(s.analysed);
    if (segmenter_->info().classes == ClassSet::kAgroscapes)
      s.small_labels = RemapLabels(s.small_labels, AgroscapesToAdaptation());
  } else {
    s.small_labels = SegmentExcessGreen(s.analysed, options_.excess_green);
  }
  s.labels = s.small_labels;
  if (s.labels.size() != bgr.size()) cv::resize(s.small_labels, s.labels, bgr.size(), 0, 0, cv::INTER_NEAREST);
  return s;
}

cv::Mat Pipeline::OverlayOf(const cv::Mat& bgr) const {
  return OverlayLabels(bgr, Segment(bgr).labels, ClassSet::kAdaptation);
}

FrameResult Pipeline::Process(const cv::Mat& bgr) const {
  const auto start = std::chrono::steady_clock::now();
  const Segmentation seg = Segment(bgr);
  FrameResult result;
  result.size = {bgr.cols, bgr.rows};
  result.labels = seg.labels;
  result.overlay = OverlayLabels(bgr, seg.labels, ClassSet::kAdaptation);
  result.timing.segmentation_ms = MillisecondsSince(start);

  const auto lines_start = std::chrono::steady_clock::now();
  const ImageSize small{seg.analysed.cols, seg.analysed.rows};
  std::vector<ScoredLine> found;
  if (line_detector_) {
    const LineModelInfo& info = line_detector_->info();
    result.line_kind = info.line_kind;
    cv::Mat input = seg.analysed;
    if (info.input_kind == "overlay")  // the frame's own overlay, unless it was analysed smaller
      input = seg.analysed.size() == bgr.size() ? result.overlay
                                                : OverlayLabels(seg.analysed, seg.small_labels, ClassSet::kAdaptation);
    found = line_detector_->Detect(input);
  } else {
    result.line_kind = "row";
    found = DetectCropRows(seg.small_labels == adaptation::kVegetation, options_.rows);
  }
  for (const ScoredLine& l : found)
    if (auto line = ClipToImage(ScaleLine(l.line, small, result.size), result.size)) result.lines.push_back({*line, l.score});
  result.lane = EstimateLane(result.lines, result.size, options_.lane);
  result.timing.lines_ms = MillisecondsSince(lines_start);
  result.timing.total_ms = MillisecondsSince(start);
  return result;
}

}  // namespace agronav

#include "agronav/pipeline.hpp"

#include <chrono>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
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
  excess_green.Validate();
  rows.Validate();
  lane.Validate();
}

Pipeline::Pipeline(PipelineOptions options) : options_(std::move(options)) {
  options_.Validate();
  if (options_.method == Method::kLearned) {
    SegmenterOptions seg;
    seg.input_width = options_.seg_input_width;
    segmenter_ = LearnedSegmenter::Load(options_.seg_model, seg);
  }
}

Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;

FrameResult Pipeline::Process(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("pipeline input must be a non-empty 8-bit BGR image");
  const auto start = std::chrono::steady_clock::now();
  FrameResult result;
  result.size = {bgr.cols, bgr.rows};

  cv::Mat analysed = bgr;
  if (bgr.cols > options_.analysis_width) {
    const int height = std::max(1, static_cast<int>(std::lround(double(bgr.rows) * options_.analysis_width / bgr.cols)));
    cv::resize(bgr, analysed, cv::Size(options_.analysis_width, height), 0, 0, cv::INTER_AREA);
  }
  cv::Mat small_labels;
  if (segmenter_) {
    small_labels = segmenter_->Segment(analysed);
    if (segmenter_->info().classes == ClassSet::kAgroscapes)
      small_labels = RemapLabels(small_labels, AgroscapesToAdaptation());
  } else {
    small_labels = SegmentExcessGreen(analysed, options_.excess_green);
  }
  cv::Mat labels = small_labels;
  if (labels.size() != bgr.size()) cv::resize(small_labels, labels, bgr.size(), 0, 0, cv::INTER_NEAREST);
  result.labels = labels;
  result.overlay = OverlayLabels(bgr, labels, ClassSet::kAdaptation);
  result.timing.segmentation_ms = MillisecondsSince(start);

  const auto lines_start = std::chrono::steady_clock::now();
  result.line_kind = "row";
  const ImageSize small{analysed.cols, analysed.rows};
  for (const ScoredLine& row : DetectCropRows(small_labels == adaptation::kVegetation, options_.rows)) {
    if (auto line = ClipToImage(ScaleLine(row.line, small, result.size), result.size))
      result.lines.push_back({*line, row.score});
  }
  result.lane = EstimateLane(result.lines, result.size, options_.lane);
  result.timing.lines_ms = MillisecondsSince(lines_start);
  result.timing.total_ms = MillisecondsSince(start);
  return result;
}

}  // namespace agronav

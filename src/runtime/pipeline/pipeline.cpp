#include "agronav/pipeline.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/line_detector.hpp"
#include "agronav/overlay.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/structure_rows.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr const char* kDefaultModel = "nav-fused-mobilenetv3-small-os16-hough-context.agronav";

std::string OtherLineKind(const std::string& kind) { return kind == "row" ? "boundary" : "row"; }

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

fs::path ProgramDirectory() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : exe.parent_path();
}

}  // namespace

std::string ToString(Method method) {
  switch (method) {
    case Method::kFused: return "fused";
    case Method::kLearned: return "learned";
    case Method::kClassical: return "classical";
  }
  return "?";
}

Method ParseMethod(const std::string& name) {
  if (name == "fused") return Method::kFused;
  if (name == "learned") return Method::kLearned;
  if (name == "classical") return Method::kClassical;
  throw ConfigError("method = '" + name + "': must be fused, learned or classical");
}

std::string DefaultModelPath() {
  if (const char* env = std::getenv("AGRONAV_MODEL"); env && *env) return env;
  std::vector<fs::path> candidates;
  const fs::path program = ProgramDirectory();
  if (!program.empty()) {
    candidates.push_back(program / "../../models" / kDefaultModel);             // build/bin in a checkout
    candidates.push_back(program / "../share/agronav/models" / kDefaultModel);  // installed
  }
  candidates.push_back(fs::path("models") / kDefaultModel);
  std::string looked;
  for (const fs::path& c : candidates) {
    if (fs::is_regular_file(c)) return fs::weakly_canonical(c).string();
    looked += (looked.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw ConfigError(fmt::format("the fused model {} is not in {} (train one with agronav train fused, then give "
                                "--model or set AGRONAV_MODEL)",
                                kDefaultModel, looked));
}

void UseLineModel(PipelineOptions& options, const std::string& line_model, bool method_named) {
  options.line_model = line_model;
  if (!method_named && !line_model.empty() && options.RunsFusedModel()) options.method = Method::kClassical;
}

void PipelineOptions::Validate() const {
  if (analysis_width < 64)
    throw ConfigError("analysis_width = " + std::to_string(analysis_width) + ": must be >= 64");
  if (method == Method::kLearned && seg_model.empty() && !overlay_input)
    throw ConfigError("method = learned needs seg_model (a file made by agronav train seg), e.g. --seg-model models/seg.agronav");
  if (RunsFusedModel() && !line_model.empty())
    throw ConfigError("line_model = '" + line_model + "' is for methods learned and classical (the fused model finds "
                      "its own lines): add --method classical or learned, or drop the line model");
  if (!line_kind.empty() && line_kind != "row" && line_kind != "boundary")
    throw ConfigError("line_kind = '" + line_kind + "': must be row or boundary");
  if (!line_kind.empty() && !RunsFusedModel())
    throw ConfigError("line_kind chooses among the fused model's lines: it needs method fused without overlay input "
                      "(a line model has one kind, recorded in it)");
  if (seg_input_width < 32) throw ConfigError("seg_input_width = " + std::to_string(seg_input_width) + ": must be >= 32");
  if (!(line_threshold > 0 && line_threshold < 1))
    throw ConfigError("line_threshold = " + std::to_string(line_threshold) + ": must be in (0, 1)");
  if (!(fused_threshold > 0 && fused_threshold < 1))
    throw ConfigError("fused_threshold = " + std::to_string(fused_threshold) + ": must be in (0, 1)");
  if (mask_refinement) {
    const MaskRefinement& m = *mask_refinement;
    if (m.radius < 1 || m.radius > 64 || !(m.eps > 0))
      throw ConfigError("mask_refinement: radius must be in [1, 64] and eps > 0 (radius " + std::to_string(m.radius) +
                        ", eps " + std::to_string(m.eps) + ")");
    if (!(m.vegetation_weight > 0 && m.vegetation_weight <= 10))
      throw ConfigError("mask_refinement.vegetation_weight = " + std::to_string(m.vegetation_weight) +
                        ": must be in (0, 10]");
  }
  if (!(fused_fallback_threshold >= 0 && fused_fallback_threshold < 1))
    throw ConfigError("fused_fallback_threshold = " + std::to_string(fused_fallback_threshold) +
                      ": must be in [0, 1) (0: no second reading)");
  if (max_lines < 0) throw ConfigError("max_lines = " + std::to_string(max_lines) + ": must be >= 0");
  excess_green.Validate();
  rows.Validate();
  vanishing_point.Validate();
  horizon.Validate();
  structure_rows.Validate();
  curves.Validate();
  lane.Validate();
}

Pipeline::Pipeline(PipelineOptions options) : options_(std::move(options)) {
  options_.Validate();
  options_.precision = PrecisionThisCpuRuns(options_.precision, &precision_notice_);
  HoughDecodeOptions decode;
  decode.threshold = options_.line_threshold;
  decode.max_lines = options_.max_lines;
  if (options_.overlay_input) {
    // Only the line stage runs: a line model must expect overlays.
  } else if (options_.method == Method::kFused) {
    FusedModelOptions fused;
    fused.decode = decode;
    fused.decode.threshold = options_.fused_threshold;
    fused.precision = options_.precision;
    fused.mask_refinement = options_.mask_refinement;
    fused_ = FusedModel::Load(options_.model.empty() ? DefaultModelPath() : options_.model, fused);
    fused_line_kind_ = options_.line_kind.empty() ? fused_->info().default_line_kind : options_.line_kind;
  } else if (options_.method == Method::kLearned) {
    SegmenterOptions seg;
    seg.input_width = options_.seg_input_width;
    seg.precision = options_.precision;
    segmenter_ = LearnedSegmenter::Load(options_.seg_model, seg);
  }
  if (!options_.line_model.empty() && !fused_) {
    LineDetectorOptions lines;
    lines.decode = decode;
    lines.precision = options_.precision;
    line_detector_ = LearnedLineDetector::Load(options_.line_model, lines);
    if (options_.overlay_input && line_detector_->info().input_kind != "overlay")
      throw ConfigError(options_.line_model + " was trained on " + line_detector_->info().input_kind +
                        " frames: overlay input needs a line model trained on overlays");
  }
}

Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;

struct Pipeline::Segmentation {
  cv::Mat analysed;      // the frame at analysis width
  cv::Mat small_labels;  // adaptation classes at analysis width (empty with overlay input)
  cv::Mat labels;        // at the frame's size
  std::vector<ScoredLine> fused_lines;  // the fused network's, at analysis width
  std::optional<FusedAnalysis> fused;   // its maps, for the other kind when needed
};

Pipeline::Segmentation Pipeline::Segment(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("pipeline input must be a non-empty 8-bit BGR image");
  Segmentation s;
  s.analysed = bgr;
  if (bgr.cols > options_.analysis_width) {
    const int height = std::max(1, static_cast<int>(std::lround(double(bgr.rows) * options_.analysis_width / bgr.cols)));
    cv::resize(bgr, s.analysed, cv::Size(options_.analysis_width, height), 0, 0, cv::INTER_AREA);
  }
  if (options_.overlay_input) return s;
  if (fused_) {
    s.fused = fused_->Analyse(s.analysed);
    s.small_labels = s.fused->labels;
    s.fused_lines = fused_->Lines(*s.fused, fused_line_kind_);
  } else if (segmenter_) {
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
  if (options_.overlay_input) return bgr;
  return OverlayLabels(bgr, Segment(bgr).labels, ClassSet::kAdaptation);
}

// The lines at analysis width, and their kind into `result`.
std::vector<ScoredLine> Pipeline::LinesOf(const cv::Mat& bgr, const Segmentation& seg, FrameResult& result) const {
  if (fused_) {
    result.line_kind = fused_line_kind_;
    result.line_source = "network";
    return seg.fused_lines;
  }
  if (line_detector_) {
    const LineModelInfo& info = line_detector_->info();
    result.line_kind = info.line_kind;
    result.line_source = "network";
    cv::Mat input = seg.analysed;
    if (info.input_kind == "overlay" && !options_.overlay_input)  // the frame's own overlay, unless it was analysed smaller
      input = seg.analysed.size() == bgr.size() ? result.overlay
                                                : OverlayLabels(seg.analysed, seg.small_labels, ClassSet::kAdaptation);
    return line_detector_->Detect(input);
  }
  result.line_kind = "row";
  result.line_source = "vegetation";
  const cv::Mat vegetation = options_.overlay_input
                                 ? SegmentExcessGreen(seg.analysed, options_.excess_green) == adaptation::kVegetation
                                 : seg.small_labels == adaptation::kVegetation;
  return DetectCropRows(vegetation, options_.rows);
}

// Each row line's curve on the vegetation mask; the lane's centerline and
// steering follow the curves of its two lines where both have one.
void Pipeline::FollowRowCurves(FrameResult& result) const {
  // Rows of the structure have no vegetation to bend along.
  if (!options_.curves.enabled || result.line_kind != "row" || result.line_source == kStructureLineSource || result.labels.empty())
    return;
  const cv::Mat vegetation = result.labels == adaptation::kVegetation;
  auto same = [](const Line& a, const Line& b) {
    return a.p1.x == b.p1.x && a.p1.y == b.p1.y && a.p2.x == b.p2.x && a.p2.y == b.p2.y;
  };
  std::optional<RowCurve> left, right;
  for (ScoredLine& l : result.lines) {
    const std::optional<RowCurve> curve = FitRowCurve(l.line, vegetation, options_.curves);
    if (!curve) continue;
    l.points = curve->points;
    if (result.lane.lane && same(l.line, result.lane.lane->left)) left = curve;
    if (result.lane.lane && same(l.line, result.lane.lane->right)) right = curve;
  }
  if (result.lane.status == LaneStatus::kOk && left && right)
    FollowCurves(*left, *right, result.size, options_.lane, result.lane);
}

// The lines (at analysis width `small`) in the frame's pixels, kept where they
// are below the horizon and agree on the vanishing point, and the lane they
// bound.
void Pipeline::LocateLane(const std::vector<ScoredLine>& found, ImageSize small, FrameResult& result) const {
  result.lines.clear();
  for (const ScoredLine& l : found)
    if (auto line = ClipToImage(ScaleLine(l.line, small, result.size), result.size)) result.lines.push_back({*line, l.score, {}});
  result.lines = KeepLinesBelowHorizon(result.lines, result.horizon, result.size, options_.horizon);
  if (fused_ || line_detector_) result.lines = FitVanishingPoint(result.lines, result.size, options_.vanishing_point).lines;
  result.lane = EstimateLane(result.lines, result.size, options_.lane);
}

// No lane from the recommended kind at fused_threshold: the model's other
// kind from the same pass (e.g. rows in a view unlike the real row sets),
// then both at the fallback threshold; the first that gives a lane.
void Pipeline::ReadTheMapsAgain(const FusedAnalysis& analysis, ImageSize small, FrameResult& result) const {
  std::vector<std::pair<std::string, double>> readings;
  const std::string kind = result.line_kind, other = OtherLineKind(kind);
  if (options_.line_kind.empty()) readings.emplace_back(other, options_.fused_threshold);
  const double fallback = options_.fused_fallback_threshold;
  if (fallback > 0 && fallback < options_.fused_threshold) {
    readings.emplace_back(kind, fallback);
    if (options_.line_kind.empty()) readings.emplace_back(other, fallback);
  }
  for (const auto& [line_kind, threshold] : readings) {
    FrameResult again = result;
    again.line_kind = line_kind;
    LocateLane(fused_->Lines(analysis, line_kind, threshold), small, again);
    if (again.lane.status == LaneStatus::kOk) {
      result = std::move(again);
      return;
    }
  }
}

// Bare ground, the horizon in view: rows in the ground's structure (ridges
// and furrows, tracks), which neither green nor a network trained on green
// rows sees well.
void Pipeline::ReadTheStructure(const cv::Mat& analysed, const Line& horizon, FrameResult& result) const {
  FrameResult again = result;
  again.line_kind = "row";
  again.line_source = kStructureLineSource;
  LocateLane(DetectStructureRows(analysed, horizon, options_.structure_rows), {analysed.cols, analysed.rows}, again);
  if (again.lane.status == LaneStatus::kOk) result = std::move(again);
}

FrameResult Pipeline::Process(const cv::Mat& bgr) const {
  const auto start = std::chrono::steady_clock::now();
  const Segmentation seg = Segment(bgr);
  FrameResult result;
  result.method = options_.method;
  result.size = {bgr.cols, bgr.rows};
  result.labels = seg.labels;
  result.overlay = options_.overlay_input ? bgr : OverlayLabels(bgr, seg.labels, ClassSet::kAdaptation);
  const ImageSize small{seg.analysed.cols, seg.analysed.rows};
  const std::optional<Line> horizon = EstimateHorizon(seg.small_labels, options_.horizon);
  if (horizon) result.horizon = ScaleLine(*horizon, small, result.size);
  result.timing.segmentation_ms = MillisecondsSince(start);

  const auto lines_start = std::chrono::steady_clock::now();
  const StructureRowOptions& structure = options_.structure_rows;
  const double green = horizon && structure.enabled ? VegetationShareBelow(seg.small_labels, *horizon) : 1.0;
  const bool structure_first = green <= structure.max_vegetation_share_first;
  if (structure_first) ReadTheStructure(seg.analysed, *horizon, result);
  if (result.lane.status != LaneStatus::kOk) {
    LocateLane(LinesOf(bgr, seg, result), small, result);
    if (result.lane.status != LaneStatus::kOk && seg.fused) ReadTheMapsAgain(*seg.fused, small, result);
  }
  if (result.lane.status != LaneStatus::kOk && !structure_first && green <= structure.max_vegetation_share)
    ReadTheStructure(seg.analysed, *horizon, result);
  FollowRowCurves(result);
  result.timing.lines_ms = MillisecondsSince(lines_start);
  result.timing.total_ms = MillisecondsSince(start);
  return result;
}

}  // namespace agronav

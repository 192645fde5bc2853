#include "agronav/tools/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/overlay.hpp"
#include "agronav/progress.hpp"
#include "eval_report.hpp"

namespace agronav {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

const cv::Scalar kTruthColour(0, 255, 0);
const cv::Scalar kPredictionColour(255, 255, 0);

// NaN (an undefined IoU) becomes null in JSON.
json Number(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

json SummaryJson(const Summary& s) { return {{"median", s.median}, {"mean", s.mean}, {"p95", s.p95}, {"count", s.count}}; }

void DrawLines(cv::Mat& image, const std::vector<Line>& lines, const cv::Scalar& colour, int thickness) {
  for (const Line& l : lines)
    cv::line(image, cv::Point2d(l.p1.x, l.p1.y), cv::Point2d(l.p2.x, l.p2.y), colour, thickness, cv::LINE_AA);
}

void Caption(cv::Mat& image, const std::string& text) {
  cv::rectangle(image, cv::Point(0, 0), cv::Point(image.cols, 22), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(image, text, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// Indices of the `n` lowest scores (ties by index), worst first.
std::vector<size_t> Worst(const std::vector<double>& scores, int n) {
  std::vector<size_t> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  order.resize(std::min<size_t>(order.size(), std::max(0, n)));
  return order;
}

std::string Prepare(const EvalOutput& output) {
  EnsureWritableDirectory(output.output_dir);
  EnsureWritableDirectory((fs::path(output.output_dir) / "worst").string());
  return output.output_dir;
}

void WriteFile(const std::string& dir, const std::string& name, const std::string& text) {
  WriteTextAtomic((fs::path(dir) / name).string(), text);
}

// The lane the data set's own lines define.
LaneEstimate TrueLane(const LineSample& sample, const LaneOptions& lane) {
  std::vector<ScoredLine> lines;
  for (const Line& l : sample.lines) lines.push_back({l, 1.0, {}});
  return EstimateLane(lines, {sample.image.cols, sample.image.rows}, lane);
}

// The true steering: from the data set's centerline where it has one, else
// from the lane its lines define.
std::optional<Steering> TrueSteering(const LineSample& sample, const LaneOptions& lane) {
  if (!sample.centerline.empty()) return SteeringFromCenterline(sample.centerline, {sample.image.cols, sample.image.rows});
  return TrueLane(sample, lane).steering;
}

// A predicted label map at the size of the sample's labels.
cv::Mat PredictAtLabelSize(SegPredictor& predictor, const SegSample& sample) {
  cv::Mat predicted = predictor.Predict(sample);
  if (predicted.size() != sample.labels.size())
    cv::resize(predicted, predicted, sample.labels.size(), 0, 0, cv::INTER_NEAREST);
  return predicted;
}

std::string WorstPath(const std::string& dir, int rank, const std::string& id) {
  return (fs::path(dir) / "worst" / fmt::format("{:02}_{}.jpg", rank + 1, id)).string();
}

// Writes worst/NN_<id>.jpg and keeps the picture for the report.
void KeepWorst(const std::string& dir, std::vector<WorstCase>& worst, WorstCase picture) {
  WriteImageAtomic(WorstPath(dir, static_cast<int>(worst.size()), picture.id), picture.picture);
  worst.push_back(std::move(picture));
}

EvalPageHeader Header(std::string kind, const std::string& dataset, const EvalOutput& output, size_t images) {
  return {std::move(kind), dataset, output.description, static_cast<long long>(images)};
}

}  // namespace

SegSpace ParseSegSpace(const std::string& name) {
  if (name == "vegetation") return SegSpace::kVegetation;
  if (name == "adaptation") return SegSpace::kAdaptation;
  throw ConfigError("space = '" + name + "': must be vegetation or adaptation");
}

LineEvalReport EvaluateLines(const LineDataset& data, LinePredictor& predictor, const EaOptions& options,
                             const EvalOutput& output) {
  const std::string dir = Prepare(output);
  LineEvalReport report;
  LineCounts total;
  std::vector<double> image_f;
  std::ostringstream csv;
  csv << "id,image,predicted,true,tp@0.5,mean_f\n";
  auto bar = MakeProgressBar(output.show_progress, "lines " + data.name(), static_cast<long long>(data.size()));
  for (size_t i = 0; i < data.size(); ++i) {
    const LineSample sample = data.Get(i);
    const LinePrediction prediction = predictor.Predict(sample);
    const LineCounts counts =
        CountLineMatches(prediction.lines, sample.lines, {sample.image.cols, sample.image.rows}, options);
    total.Merge(counts);
    image_f.push_back(LineMetricsFrom(counts).mean_f);
    report.predicted_lines += static_cast<long long>(prediction.lines.size());
    report.true_lines += static_cast<long long>(sample.lines.size());
    csv << fmt::format("{},{},{},{},{},{:.6f}\n", sample.id, sample.image_path, prediction.lines.size(),
                       sample.lines.size(), counts.tp[49], image_f.back());
    if (bar) bar->Update(static_cast<long long>(i + 1));
  }
  if (bar) bar->Finish();
  report.images = static_cast<long long>(data.size());
  report.metrics = LineMetricsFrom(total);

  const LineMetrics& m = report.metrics;
  json j = {{"dataset", data.name()},
            {"line_kind", data.line_kind()},
            {"protocol", options.frame400 ? "EA-score in the 400x400 frame (DHT)" : "EA-score in image pixels"},
            {"images", report.images},
            {"predicted_lines", report.predicted_lines},
            {"true_lines", report.true_lines},
            {"mean_precision", m.mean_precision},
            {"mean_recall", m.mean_recall},
            {"mean_f", m.mean_f},
            {"f_at_0.95", m.f_at_95},
            {"precision", m.precision},
            {"recall", m.recall},
            {"f", m.f}};
  WriteFile(dir, "metrics.json", j.dump(2) + "\n");
  WriteFile(dir, "per_image.csv", csv.str());

  std::vector<WorstCase> worst;
  for (size_t index : Worst(image_f, output.worst_cases)) {
    const LineSample sample = data.Get(index);
    cv::Mat picture = sample.image.clone();
    const int thickness = std::max(2, std::max(picture.cols, picture.rows) / 150);
    DrawLines(picture, sample.lines, kTruthColour, thickness + 2);
    DrawLines(picture, predictor.Predict(sample).lines, kPredictionColour, thickness);
    const std::string score = fmt::format("mean F {:.3f}", image_f[index]);
    Caption(picture, sample.id + "  " + score + "  truth green, prediction cyan");
    KeepWorst(dir, worst, {picture, sample.id, score});
  }
  LineEvalPage(Header("lines", data.name(), output, data.size()), j["protocol"].get<std::string>(), report, image_f, worst)
      .Write((fs::path(dir) / "report.html").string());
  return report;
}

SegEvalReport EvaluateSegmentation(const SegDataset& data, SegPredictor& predictor, SegSpace space,
                                   const EvalOutput& output) {
  const std::string dir = Prepare(output);
  // Both sides are brought into the evaluation space.
  auto to_space = [space](const cv::Mat& labels, ClassSet set) {
    if (space == SegSpace::kVegetation) return VegetationLabels(labels, set);
    return set == ClassSet::kAgroscapes ? RemapLabels(labels, AgroscapesToAdaptation()) : labels;
  };
  SegEvalReport report;
  report.class_names = space == SegSpace::kVegetation ? std::vector<std::string>{"not vegetation", "vegetation"}
                                                      : std::vector<std::string>{};
  if (space == SegSpace::kAdaptation)
    for (const ClassInfo& c : Classes(ClassSet::kAdaptation)) report.class_names.push_back(c.name);
  const int n = static_cast<int>(report.class_names.size());

  ConfusionMatrix total(n);
  std::vector<double> image_miou;
  std::ostringstream csv;
  csv << "id,image,miou,pixel_accuracy";
  for (const std::string& name : report.class_names) csv << ",iou_" << name;
  csv << "\n";
  auto bar = MakeProgressBar(output.show_progress, "segmentation " + data.name(), static_cast<long long>(data.size()));
  for (size_t i = 0; i < data.size(); ++i) {
    const SegSample sample = data.Get(i);
    const cv::Mat predicted = PredictAtLabelSize(predictor, sample);
    ConfusionMatrix image(n);
    image.Add(to_space(predicted, predictor.classes()), to_space(sample.labels, data.classes()));
    total.Merge(image);
    image_miou.push_back(image.MeanIoU());
    csv << fmt::format("{},{},{:.6f},{:.6f}", sample.id, sample.image_path, image.MeanIoU(), image.PixelAccuracy());
    for (double v : image.IoU()) csv << (std::isnan(v) ? std::string(",") : fmt::format(",{:.6f}", v));
    csv << "\n";
    if (bar) bar->Update(static_cast<long long>(i + 1));
  }
  if (bar) bar->Finish();
  report.images = static_cast<long long>(data.size());
  report.iou = total.IoU();
  report.mean_iou = total.MeanIoU();
  report.pixel_accuracy = total.PixelAccuracy();

  json per_class = json::object();
  for (int c = 0; c < n; ++c) per_class[report.class_names[c]] = Number(report.iou[c]);
  const json j = {{"dataset", data.name()},
                  {"space", space == SegSpace::kVegetation ? "vegetation" : "adaptation"},
                  {"images", report.images},
                  {"iou", per_class},
                  {"mean_iou", Number(report.mean_iou)},
                  {"pixel_accuracy", Number(report.pixel_accuracy)}};
  WriteFile(dir, "metrics.json", j.dump(2) + "\n");
  WriteFile(dir, "per_image.csv", csv.str());

  // NaN (nothing labelled) sorts last: replace by +inf for the ranking.
  std::vector<double> ranking = image_miou;
  for (double& v : ranking)
    if (std::isnan(v)) v = INFINITY;
  std::vector<WorstCase> worst;
  for (size_t index : Worst(ranking, output.worst_cases)) {
    const SegSample sample = data.Get(index);
    const cv::Mat predicted = PredictAtLabelSize(predictor, sample);
    // Image | truth | prediction, both in the adaptation colours.
    auto colour = [&](const cv::Mat& labels, ClassSet set) {
      const cv::Mat adapted = set == ClassSet::kAgroscapes ? RemapLabels(labels, AgroscapesToAdaptation()) : labels;
      return OverlayLabels(sample.image, adapted, ClassSet::kAdaptation);
    };
    cv::Mat truth = colour(sample.labels, data.classes()), guess = colour(predicted, predictor.classes());
    Caption(truth, "truth");
    const std::string score = fmt::format("mIoU {:.3f}", image_miou[index]);
    Caption(guess, "prediction  " + score);
    cv::Mat picture;
    cv::hconcat(std::vector<cv::Mat>{sample.image, truth, guess}, picture);
    const double shrink = std::min(1.0, 1800.0 / picture.cols);
    if (shrink < 1) cv::resize(picture, picture, cv::Size(), shrink, shrink, cv::INTER_AREA);
    KeepWorst(dir, worst, {picture, sample.id, score});
  }
  SegEvalPage(Header("segmentation", data.name(), output, data.size()), j["space"].get<std::string>(), report, total, image_miou, worst)
      .Write((fs::path(dir) / "report.html").string());
  return report;
}

CenterlineEvalReport EvaluateCenterline(const LineDataset& data, LinePredictor& predictor, const LaneOptions& lane,
                                        const EvalOutput& output) {
  const std::string dir = Prepare(output);
  CenterlineEvalReport report;
  std::vector<double> offset_px, offset, heading;
  std::vector<double> badness;  // for the worst cases: a missed lane is worst
  std::ostringstream csv;
  csv << "id,image,true_lane,predicted_lane,offset_error_px,offset_error,heading_error_deg\n";
  auto bar = MakeProgressBar(output.show_progress, "centerline " + data.name(), static_cast<long long>(data.size()));
  for (size_t i = 0; i < data.size(); ++i) {
    const LineSample sample = data.Get(i);
    const std::optional<Steering> truth = TrueSteering(sample, lane);
    const LinePrediction prediction = predictor.Predict(sample);
    const bool has_truth = truth.has_value(), has_prediction = prediction.steering.has_value();
    report.true_lanes += has_truth;
    report.predicted_lanes += has_prediction;
    csv << fmt::format("{},{},{},{}", sample.id, sample.image_path, int(has_truth), int(has_prediction));
    double bad = 0;
    if (has_truth && has_prediction) {
      ++report.both;
      const CenterlineError e = CenterlineErrorOf(*prediction.steering, *truth);
      offset_px.push_back(e.offset_px);
      offset.push_back(e.offset);
      heading.push_back(e.heading_deg);
      csv << fmt::format(",{:.3f},{:.6f},{:.3f}\n", e.offset_px, e.offset, e.heading_deg);
      bad = std::abs(e.offset);
    } else {
      csv << ",,,\n";
      bad = has_truth ? 1e9 : 0;  // a lane missed is the worst error
    }
    badness.push_back(-bad);
    if (bar) bar->Update(static_cast<long long>(i + 1));
  }
  if (bar) bar->Finish();
  report.images = static_cast<long long>(data.size());
  report.offset_px = SummarizeAbsolute(offset_px);
  report.offset = SummarizeAbsolute(offset);
  report.heading_deg = SummarizeAbsolute(heading);

  const json j = {{"dataset", data.name()},
                  {"images", report.images},
                  {"true_lanes", report.true_lanes},
                  {"predicted_lanes", report.predicted_lanes},
                  {"both", report.both},
                  {"abs_offset_error_px", SummaryJson(report.offset_px)},
                  {"abs_offset_error", SummaryJson(report.offset)},
                  {"abs_heading_error_deg", SummaryJson(report.heading_deg)}};
  WriteFile(dir, "metrics.json", j.dump(2) + "\n");
  WriteFile(dir, "per_image.csv", csv.str());

  std::vector<WorstCase> worst;
  for (size_t index : Worst(badness, output.worst_cases)) {
    const LineSample sample = data.Get(index);
    const LaneEstimate truth = TrueLane(sample, lane);
    const LinePrediction prediction = predictor.Predict(sample);
    cv::Mat picture = sample.image.clone();
    const int thickness = std::max(2, std::max(picture.cols, picture.rows) / 150);
    if (truth.lane) DrawLines(picture, {truth.lane->left, truth.lane->right}, kTruthColour, thickness + 2);
    DrawLines(picture, prediction.lines, kPredictionColour, thickness);
    const bool missed = badness[index] <= -1e9;
    const std::string score = missed ? "lane missed" : fmt::format("|offset error| {:.3f} W", -badness[index]);
    Caption(picture, sample.id + "  " + score);
    KeepWorst(dir, worst, {picture, sample.id, score});
  }
  CenterlineEvalPage(Header("centerline", data.name(), output, data.size()), report, offset, heading, worst)
      .Write((fs::path(dir) / "report.html").string());
  return report;
}

}  // namespace agronav

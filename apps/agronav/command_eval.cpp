#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/evaluation.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct EvalFlags {
  std::string dataset;
  std::string output = "agronav-eval";
  std::string method;  // empty: the config's, else classical
  std::string predictions;
  std::string config;
  std::string model;
  std::string line_kind;
  std::string seg_model;
  std::string line_model;
  double line_threshold = 0.1;
  bool line_threshold_given = false;  // only a given flag overrides the config
  std::string precision;
  std::string frame = "400";
  std::string space = "vegetation";
  std::string prediction_classes = "adaptation";
  int worst = 6;
  int threads = 0;
};

PipelineOptions OptionsFrom(const EvalFlags& flags) {
  PipelineOptions options = flags.config.empty() ? PipelineOptions{} : LoadPipelineOptions(flags.config);
  if (!flags.method.empty()) options.method = ParseMethod(flags.method);
  if (!flags.model.empty()) options.model = flags.model;
  if (!flags.line_kind.empty()) options.line_kind = flags.line_kind;
  if (!flags.seg_model.empty()) options.seg_model = flags.seg_model;
  if (!flags.line_model.empty()) UseLineModel(options, flags.line_model, !flags.method.empty());
  if (flags.line_threshold_given)
    (options.RunsFusedModel() ? options.fused_threshold : options.line_threshold) = flags.line_threshold;
  if (!flags.precision.empty()) options.precision = ParsePrecision(flags.precision);
  options.precision = RunnablePrecision(options.precision);
  return options;
}

std::string Source(const EvalFlags& flags) {
  if (!flags.predictions.empty()) return "predictions " + flags.predictions;
  const PipelineOptions options = OptionsFrom(flags);
  return "method " + ToString(options.method) + (options.line_model.empty() ? "" : ", line model " + options.line_model);
}

EvalOutput OutputFrom(const EvalFlags& flags) {
  EvalOutput output;
  output.output_dir = flags.output;
  output.worst_cases = flags.worst;
  output.description = Source(flags);
  return output;
}

std::unique_ptr<LinePredictor> LinePredictorFrom(const EvalFlags& flags, std::unique_ptr<Pipeline>& pipeline) {
  if (!flags.predictions.empty()) return JsonlLinePredictor(flags.predictions);
  pipeline = std::make_unique<Pipeline>(OptionsFrom(flags));
  return PipelineLinePredictor(*pipeline);
}


int EvalLines(const EvalFlags& flags) {
  ConfigureThreads(flags.threads);
  const auto data = OpenLineDataset(ParseDatasetSpec(flags.dataset));
  std::unique_ptr<Pipeline> pipeline;
  const auto predictor = LinePredictorFrom(flags, pipeline);
  EaOptions options;
  options.frame400 = flags.frame == "400";
  const LineEvalReport r = EvaluateLines(*data, *predictor, options, OutputFrom(flags));
  std::printf("%s\n", fmt::format("lines: {} ({} images, {} true / {} predicted lines), {}", data->name(), r.images,
                                  r.true_lines, r.predicted_lines, Source(flags))
                          .c_str());
  std::printf("  EA-score (%s)   Avg. P %.4f   Avg. R %.4f   Avg. F %.4f   F@0.95 %.4f\n",
              options.frame400 ? "400x400 frame" : "image frame", r.metrics.mean_precision, r.metrics.mean_recall,
              r.metrics.mean_f, r.metrics.f_at_95);
  std::printf("  written: %s/report.html, metrics.json, per_image.csv, worst/\n", flags.output.c_str());
  return 0;
}

int EvalSeg(const EvalFlags& flags) {
  ConfigureThreads(flags.threads);
  const auto data = OpenSegDataset(ParseDatasetSpec(flags.dataset));
  std::unique_ptr<Pipeline> pipeline;
  std::unique_ptr<SegPredictor> predictor;
  if (!flags.predictions.empty()) {
    predictor = DirectorySegPredictor(flags.predictions, ParseClassSet(flags.prediction_classes));
  } else {
    pipeline = std::make_unique<Pipeline>(OptionsFrom(flags));
    predictor = PipelineSegPredictor(*pipeline);
  }
  const SegEvalReport r = EvaluateSegmentation(*data, *predictor, ParseSegSpace(flags.space), OutputFrom(flags));
  std::printf("segmentation: %s (%lld images, %s space), %s\n", data->name().c_str(), r.images, flags.space.c_str(),
              Source(flags).c_str());
  for (size_t c = 0; c < r.iou.size(); ++c)
    std::printf("  IoU %-15s %s\n", r.class_names[c].c_str(),
                std::isnan(r.iou[c]) ? "  n/a" : fmt::format("{:.4f}", r.iou[c]).c_str());
  std::printf("  mIoU %.4f   pixel accuracy %.4f\n", r.mean_iou, r.pixel_accuracy);
  std::printf("  written: %s/report.html, metrics.json, per_image.csv, worst/\n", flags.output.c_str());
  return 0;
}

int EvalCenterline(const EvalFlags& flags) {
  ConfigureThreads(flags.threads);
  const auto data = OpenLineDataset(ParseDatasetSpec(flags.dataset));
  std::unique_ptr<Pipeline> pipeline;
  const auto predictor = LinePredictorFrom(flags, pipeline);
  const LaneOptions lane = OptionsFrom(flags).lane;
  const CenterlineEvalReport r = EvaluateCenterline(*data, *predictor, lane, OutputFrom(flags));
  std::printf("centerline: %s (%lld images: %lld with a true lane, %lld with a predicted lane, %lld both), %s\n",
              data->name().c_str(), r.images, r.true_lanes, r.predicted_lanes, r.both, Source(flags).c_str());
  std::printf("  |offset error|  px: median %.2f  mean %.2f  p95 %.2f    of width: median %.4f  mean %.4f  p95 %.4f\n",
              r.offset_px.median, r.offset_px.mean, r.offset_px.p95, r.offset.median, r.offset.mean, r.offset.p95);
  std::printf("  |heading error| deg: median %.2f  mean %.2f  p95 %.2f\n", r.heading_deg.median, r.heading_deg.mean,
              r.heading_deg.p95);
  std::printf("  written: %s/report.html, metrics.json, per_image.csv, worst/\n", flags.output.c_str());
  return 0;
}

CLI::App* AddCommon(CLI::App& parent, const std::string& name, const std::string& help, EvalFlags& flags,
                    const std::string& dataset_help) {
  CLI::App* c = parent.add_subcommand(name, help);
  c->add_option("-d,--dataset", flags.dataset, dataset_help)->required();
  c->add_option("-o,--output", flags.output, "Output directory (report.html, metrics.json, per_image.csv, worst/)")
      ->capture_default_str();
  AddMethodFlags(*c, flags.method, flags.model, flags.line_kind);
  c->add_option("--config", flags.config, "YAML pipeline options for --method")->check(CLI::ExistingFile);
  c->add_option("--seg-model", flags.seg_model, "Segmentation model for --method learned");
  c->add_option("--line-model", flags.line_model, "Deep Hough line model (agronav train lines) instead of crop-row voting");
  c->add_option("--line-threshold", flags.line_threshold,
                "Probability threshold of the Hough map of the model that runs: a line model's (line_threshold, "
                "default 0.1) or the fused model's (fused_threshold, default 0.2); the config's when not given")
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--worst", flags.worst, "Number of worst-case pictures")->check(CLI::Range(0, 1000))->capture_default_str();
  AddPrecisionFlag(*c, flags.precision);
  AddThreadsFlag(*c, flags.threads);
  return c;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* eval = app.add_subcommand("eval", "Measure segmentation, lines or centerline against a labelled data set");
  eval->require_subcommand(1);
  const std::string line_sets = "Line data set KIND:PATH[:SPLIT]: crdld, sel or nkl (e.g. crdld:../shared/data/crdld-train:val)";

  CLI::App* lines = AddCommon(*eval, "lines", "EA-score precision / recall / F (the DHT protocol)", *flags, line_sets);
  lines->add_option("--predictions", flags->predictions, "results.jsonl of `agronav run` instead of --method")
      ->check(CLI::ExistingFile);
  lines->add_option("--frame", flags->frame, "Score in the 400x400 frame (published protocol) or in image pixels")
      ->check(CLI::IsMember({"400", "image"}))
      ->capture_default_str();
  lines->callback([flags, lines, &exit_code] {
    flags->line_threshold_given = lines->count("--line-threshold") > 0;
    exit_code = EvalLines(*flags);
  });

  CLI::App* seg = AddCommon(*eval, "seg", "Confusion matrix, per-class IoU, mIoU, pixel accuracy", *flags,
                            "Segmentation data set KIND:PATH[:SPLIT]: agroscapes, cvat, cwfid, peanut, perspective-veg, dpa-maize, "
                            "cityscapes (e.g. cwfid:../shared/data/cwfid:test)");
  seg->add_option("--predictions", flags->predictions, "Directory of <stem>.png label maps instead of --method")
      ->check(CLI::ExistingDirectory);
  seg->add_option("--prediction-classes", flags->prediction_classes, "Class set of the --predictions labels")
      ->check(CLI::IsMember({"agroscapes", "adaptation"}))
      ->capture_default_str();
  seg->add_option("--space", flags->space, "Score vegetation vs the rest, or the 8 adaptation classes")
      ->check(CLI::IsMember({"vegetation", "adaptation"}))
      ->capture_default_str();
  seg->callback([flags, seg, &exit_code] {
    flags->line_threshold_given = seg->count("--line-threshold") > 0;
    exit_code = EvalSeg(*flags);
  });

  CLI::App* centerline = AddCommon(*eval, "centerline", "Lateral offset and heading errors of the lane centre",
                                   *flags, line_sets);
  centerline->add_option("--predictions", flags->predictions, "results.jsonl of `agronav run` instead of --method")
      ->check(CLI::ExistingFile);
  centerline->callback([flags, centerline, &exit_code] {
    flags->line_threshold_given = centerline->count("--line-threshold") > 0;
    exit_code = EvalCenterline(*flags);
  });
}

}  // namespace agronav::cli

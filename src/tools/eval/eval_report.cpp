#include "eval_report.hpp"

#include <cmath>

#include <fmt/format.h>

namespace agronav {
namespace {

constexpr int kBins = 20;

std::string Fixed(double v, int decimals = 4) { return std::isnan(v) ? "-" : fmt::format("{:.{}f}", v, decimals); }

HtmlReport Page(const EvalPageHeader& header) {
  HtmlReport page("agronav eval " + header.kind + ": " + header.dataset);
  page.AddSummary({{"data set", header.dataset}, {"images", std::to_string(header.images)}});
  if (!header.description.empty()) page.AddSummary({{"evaluated", header.description}});
  return page;
}

void Files(HtmlReport& page) {
  page.AddSection("Files");
  page.AddLink("metrics.json (every number)", "metrics.json");
  page.AddLink("per_image.csv (one row per image)", "per_image.csv");
}

void Worst(HtmlReport& page, const std::vector<WorstCase>& worst, const std::string& legend) {
  if (worst.empty()) return;
  page.AddSection("Worst images");
  page.AddText(legend);
  for (size_t i = 0; i < worst.size(); ++i)
    page.AddPicture(worst[i].picture, fmt::format("{}. {}: {}", i + 1, worst[i].id, worst[i].score), 900);
}

std::string Summarized(const Summary& s, const std::string& unit, int decimals) {
  return fmt::format("median {} {u}, mean {} {u}, p95 {} {u} ({} images)", Fixed(s.median, decimals),
                     Fixed(s.mean, decimals), Fixed(s.p95, decimals), s.count, fmt::arg("u", unit));
}

}  // namespace

HtmlReport LineEvalPage(const EvalPageHeader& header, const std::string& protocol, const LineEvalReport& report,
                        const std::vector<double>& image_f, const std::vector<WorstCase>& worst) {
  HtmlReport page = Page(header);
  const LineMetrics& m = report.metrics;
  page.AddSummary({{"protocol", protocol},
                   {"lines", fmt::format("{} true, {} predicted", report.true_lines, report.predicted_lines)},
                   {"Avg. precision", Fixed(m.mean_precision)},
                   {"Avg. recall", Fixed(m.mean_recall)},
                   {"Avg. F", Fixed(m.mean_f)},
                   {"F at EA 0.95", Fixed(m.f_at_95)}});
  Files(page);
  page.AddSection("Metrics");
  std::vector<double> tau;
  for (int k = 1; k <= kEaThresholds; ++k) tau.push_back(k / 100.0);
  const auto as_vector = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
  page.AddFigure(LineChart{"Precision, recall and F by EA-score threshold",
                           "EA-score threshold",
                           "",
                           {{"precision", tau, as_vector(m.precision)},
                            {"recall", tau, as_vector(m.recall)},
                            {"F", tau, as_vector(m.f)}},
                           0.0,
                           1.0,
                           {}});
  page.AddFigure(Histogram(image_f, kBins, "Mean F of each image", "mean F"));
  Worst(page, worst, "Truth in green, prediction in cyan; lowest mean F first.");
  return page;
}

HtmlReport SegEvalPage(const EvalPageHeader& header, const std::string& space, const SegEvalReport& report,
                       const ConfusionMatrix& confusion, const std::vector<double>& image_miou,
                       const std::vector<WorstCase>& worst) {
  HtmlReport page = Page(header);
  page.AddSummary({{"classes", space},
                   {"mean IoU", Fixed(report.mean_iou)},
                   {"pixel accuracy", Fixed(report.pixel_accuracy)}});
  Files(page);
  page.AddSection("Metrics");
  std::vector<std::vector<std::string>> rows;
  BarChart bars{"IoU of each class", "class", "IoU", {}, {}, {}};
  for (size_t c = 0; c < report.class_names.size(); ++c) {
    long long labelled = 0;
    for (int p = 0; p < confusion.num_classes(); ++p) labelled += confusion.count(static_cast<int>(c), p);
    rows.push_back({report.class_names[c], Fixed(report.iou[c]), std::to_string(labelled)});
    if (!std::isnan(report.iou[c])) {
      bars.labels.push_back(report.class_names[c]);
      bars.values.push_back(report.iou[c]);
    }
  }
  page.AddTable({"class", "IoU", "labelled pixels"}, rows);
  page.AddFigure(bars);
  HeatMap map{"Confusion matrix (share of each true class's pixels)", "truth", "prediction", report.class_names,
              report.class_names, {}};
  for (int t = 0; t < confusion.num_classes(); ++t) {
    map.counts.emplace_back();
    for (int p = 0; p < confusion.num_classes(); ++p) map.counts.back().push_back(static_cast<double>(confusion.count(t, p)));
  }
  page.AddFigure(map);
  page.AddFigure(Histogram(image_miou, kBins, "Mean IoU of each image", "mean IoU"));
  Worst(page, worst, "Image, truth and prediction; lowest mean IoU first.");
  return page;
}

HtmlReport CenterlineEvalPage(const EvalPageHeader& header, const CenterlineEvalReport& report,
                              const std::vector<double>& offset_errors, const std::vector<double>& heading_errors,
                              const std::vector<WorstCase>& worst) {
  HtmlReport page = Page(header);
  page.AddSummary({{"lanes", fmt::format("{} true, {} predicted, {} both", report.true_lanes, report.predicted_lanes,
                                         report.both)},
                   {"|offset error|", Summarized(report.offset, "W", 4)},
                   {"|offset error| (pixels)", Summarized(report.offset_px, "px", 1)},
                   {"|heading error|", Summarized(report.heading_deg, "deg", 2)}});
  Files(page);
  page.AddSection("Errors");
  page.AddFigure(Histogram(offset_errors, kBins, "Offset error, predicted minus true (share of the width)",
                           "offset error (W)"));
  page.AddFigure(Histogram(heading_errors, kBins, "Heading error, predicted minus true (degrees)",
                           "heading error (deg)"));
  Worst(page, worst, "True lane in green, predicted lines in cyan; missed lanes first, then the largest offset errors.");
  return page;
}

}  // namespace agronav

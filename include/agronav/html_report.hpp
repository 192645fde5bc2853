// The pages a person opens after a run or an evaluation: one self-contained
// HTML file (no scripts, nothing fetched: its content security policy allows
// only inline styles and embedded pictures). A summary table comes first,
// then sections of text, tables and figures: charts drawn as inline SVG and
// pictures embedded as base64 JPEG.
//
//   agronav::HtmlReport page("agronav run: field.mp4");
//   page.AddSummary({{"frames", "300"}, {"lanes found", "297 (99.0%)"}});
//   page.AddFigure(agronav::LineChart{"Offset", "time (s)", "offset (W)", {{"tracked", t, offset}}});
//   page.Write("out/report.html");
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace agronav {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;  // one point each; a NaN y breaks the line
  bool points = false;       // dots instead of a line
};

// Series against a shared x axis; beyond a few thousand points a series is
// drawn by its minimum and maximum per pixel column, so spikes stay visible.
struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  std::optional<double> y_min, y_max;  // the data's range where not given
  std::vector<double> guides;          // horizontal reference lines (0, a goal)
};

// A categorical state over time: states[i] holds from starts[i] to starts[i+1]
// (the last until `end`); each distinct state gets a colour, in order of
// first appearance unless `colours` names it.
struct StateTimeline {
  std::string title, x_label;
  std::vector<double> starts;
  std::vector<std::string> states;
  double end = 0;
  std::vector<std::pair<std::string, std::string>> colours;  // state -> CSS colour
};

// Bars of equal width; with `range` (a histogram's) the x axis has round
// ticks over it instead of a label under each bar.
struct BarChart {
  std::string title, x_label, y_label;
  std::vector<std::string> labels;
  std::vector<double> values;
  std::optional<std::pair<double, double>> range;
};

// Counts in a grid, each row shaded by its share of the row's total (a
// confusion matrix: rows the truth, columns the prediction).
struct HeatMap {
  std::string title, row_title, column_title;
  std::vector<std::string> row_labels, column_labels;
  std::vector<std::vector<double>> counts;
};

// Ticks covering [lo, hi], 1, 2 or 5 times a power of ten apart, about
// `count` of them; one tick when lo == hi.
std::vector<double> AxisTicks(double lo, double hi, int count = 5);
// The counts of `values` (NaNs left out) in `bins` equal bins over their
// range, labelled by each bin's lower edge.
BarChart Histogram(const std::vector<double>& values, int bins, std::string title, std::string x_label);

std::string Base64(const std::vector<unsigned char>& bytes);  // RFC 4648, with padding
std::string EscapeHtml(const std::string& text);

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  // Key and value rows shown at the top of the page (called again: appended).
  void AddSummary(const std::vector<std::pair<std::string, std::string>>& rows);
  void AddSection(const std::string& heading);
  void AddText(const std::string& text);
  // A link to a file beside the report (`href` relative to it).
  void AddLink(const std::string& text, const std::string& href);
  void AddTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
  void AddFigure(const LineChart& chart);
  void AddFigure(const StateTimeline& timeline);
  void AddFigure(const BarChart& chart);
  void AddFigure(const HeatMap& map);
  // An 8-bit BGR picture, shrunk to at most `max_width` pixels and embedded as JPEG.
  void AddPicture(const cv::Mat& bgr, const std::string& caption, int max_width = 720);

  int figures() const { return figures_; }
  std::string Html() const;
  // Atomically (WriteTextAtomic); throws OutputError.
  void Write(const std::string& path) const;

 private:
  void AddBlock(std::string html) { body_.push_back(std::move(html)); }
  void AddFigureBlock(const std::string& inner, const std::string& caption);

  std::string title_;
  std::vector<std::pair<std::string, std::string>> summary_;
  std::vector<std::string> body_;
  int figures_ = 0;
};

}  // namespace agronav

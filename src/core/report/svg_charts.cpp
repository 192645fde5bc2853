#include "svg_charts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

namespace agronav {
namespace {

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

// The plot area inside a chart of kWidth pixels: room for the legend above,
// the y labels left and the x labels below.
constexpr double kWidth = 720, kLeft = 64, kRight = 704, kTop = 40;

struct Range {
  double lo = 0, hi = 1;
};

// A range that can be divided by: widened when empty or degenerate.
Range Widened(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0, 1};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
    const double pad = std::max(0.5, std::abs(lo) * 0.1);
    return {lo - pad, hi + pad};
  }
  return {lo, hi};
}

// Decimals enough to tell ticks `step` apart.
std::string TickLabel(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 8);
  if (std::abs(v) < step * 1e-6) v = 0;  // no "-0.00"
  return fmt::format("{:.{}f}", v, decimals);
}

std::string Text(double x, double y, const std::string& text, const char* anchor = "middle", const char* extra = "") {
  return fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="{}"{}>{}</text>)", x, y, anchor, extra,
                     EscapeHtml(text));
}

std::string Open(double height, const std::string& title) {
  return fmt::format(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {} {}" width="{}" height="{}" )"
                     R"(role="img" aria-label="{}" font-family="sans-serif" font-size="11">)",
                     kWidth, height, kWidth, height, EscapeHtml(title));
}

// Coloured swatches and names in a row above the plot.
std::string Legend(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::string out;
  double x = kLeft;
  for (const auto& [name, colour] : entries) {
    out += fmt::format(R"(<rect x="{:.1f}" y="12" width="12" height="12" fill="{}"/>)", x, colour);
    out += Text(x + 16, 22, name, "start");
    x += 30 + 6.5 * static_cast<double>(name.size());
  }
  return out;
}

struct Tick {
  double value;
  std::string label;
};

// About `count` round ticks over r, labelled with the decimals their step needs.
std::vector<Tick> LabelledTicks(Range r, int count) {
  const std::vector<double> values = AxisTicks(r.lo, r.hi, count);
  const double step = values.size() > 1 ? values[1] - values[0] : 1;
  std::vector<Tick> ticks;
  for (double v : values) ticks.push_back({v, TickLabel(v, step)});
  return ticks;
}

// Grid, ticks and labels of the x axis over [kLeft, kRight] at `bottom`.
std::string XAxis(Range r, double top, double bottom, const std::string& label) {
  std::string out;
  for (const Tick& t : LabelledTicks(r, 8)) {
    const double x = kLeft + (t.value - r.lo) / (r.hi - r.lo) * (kRight - kLeft);
    out += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#ddd"/>)", x, top, bottom);
    out += Text(x, bottom + 14, t.label);
  }
  out += Text((kLeft + kRight) / 2, bottom + 32, label);
  return out;
}

std::string YAxis(Range r, double top, double bottom, const std::string& label) {
  std::string out;
  for (const Tick& t : LabelledTicks(r, 5)) {
    const double y = bottom - (t.value - r.lo) / (r.hi - r.lo) * (bottom - top);
    out += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#ddd"/>)", kLeft, y, kRight, y);
    out += Text(kLeft - 4, y + 4, t.label, "end");
  }
  const double middle = (top + bottom) / 2;
  out += Text(14, middle, label, "middle", fmt::format(R"t( transform="rotate(-90 14 {:.1f})")t", middle).c_str());
  return out;
}

std::string Frame(double top, double bottom) {
  return fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888"/>)", kLeft, top,
                     kRight - kLeft, bottom - top);
}

// The points to draw of one series: all of them, or the first, lowest and
// highest of each pixel column when there are more than two per column.
// A NaN (or a gap in the data) is kept as a break.
std::vector<std::pair<double, double>> Drawn(const ChartSeries& s, Range x, Range y, double top, double bottom) {
  const size_t n = std::min(s.x.size(), s.y.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<double, double>> out;
  auto px = [&](double v) { return kLeft + (v - x.lo) / (x.hi - x.lo) * (kRight - kLeft); };
  auto py = [&](double v) { return bottom - (std::clamp(v, y.lo, y.hi) - y.lo) / (y.hi - y.lo) * (bottom - top); };
  const bool decimate = static_cast<double>(n) > 2 * (kRight - kLeft);
  long column = std::numeric_limits<long>::min();
  size_t lo = 0, hi = 0;
  bool open = false;
  auto flush = [&] {
    if (!open) return;
    const size_t a = std::min(lo, hi), b = std::max(lo, hi);
    out.emplace_back(px(s.x[a]), py(s.y[a]));
    if (b != a) out.emplace_back(px(s.x[b]), py(s.y[b]));
    open = false;
  };
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
      flush();
      if (!out.empty() && !std::isnan(out.back().first)) out.emplace_back(nan, nan);
      continue;
    }
    if (!decimate) {
      out.emplace_back(px(s.x[i]), py(s.y[i]));
      continue;
    }
    const long c = std::lround(px(s.x[i]));
    if (c != column) {
      flush();
      column = c;
      lo = hi = i;
      open = true;
    } else {
      if (s.y[i] < s.y[lo]) lo = i;
      if (s.y[i] > s.y[hi]) hi = i;
    }
  }
  flush();
  return out;
}

std::string SeriesSvg(const std::vector<std::pair<double, double>>& points, const std::string& colour, bool dots) {
  std::string out;
  if (dots) {
    for (const auto& [x, y] : points)
      if (!std::isnan(x)) out += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2" fill="{}"/>)", x, y, colour);
    return out;
  }
  std::string d;
  bool pen_down = false;
  for (const auto& [x, y] : points) {
    if (std::isnan(x)) {
      pen_down = false;
      continue;
    }
    d += fmt::format("{}{:.1f},{:.1f} ", pen_down ? "L" : "M", x, y);
    pen_down = true;
  }
  if (d.empty()) return out;
  return fmt::format(R"(<path d="{}" fill="none" stroke="{}" stroke-width="1.5" stroke-linejoin="round"/>)", d, colour);
}

}  // namespace

std::vector<double> AxisTicks(double lo, double hi, int count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (lo > hi) std::swap(lo, hi);
  if (hi == lo) return {lo};
  const double rough = (hi - lo) / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= rough * 0.999) {
      step = m * power;
      break;
    }
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1) ticks.push_back(k * step);
  return ticks;
}

BarChart Histogram(const std::vector<double>& values, int bins, std::string title, std::string x_label) {
  BarChart chart{std::move(title), std::move(x_label), "images", {}, {}, {}};
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty() || bins < 1) return chart;
  const auto [lo_it, hi_it] = std::minmax_element(finite.begin(), finite.end());
  const Range r = Widened(*lo_it, *hi_it);
  const double width = (r.hi - r.lo) / bins;
  chart.values.assign(static_cast<size_t>(bins), 0);
  for (double v : finite) chart.values[static_cast<size_t>(std::clamp(static_cast<int>((v - r.lo) / width), 0, bins - 1))] += 1;
  for (int b = 0; b < bins; ++b) chart.labels.push_back(fmt::format("{:.3g}", r.lo + b * width));
  chart.range = {r.lo, r.hi};
  return chart;
}

namespace svg {

std::string Chart(const LineChart& chart) {
  constexpr double kHeight = 290, kBottom = 240;
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (const ChartSeries& s : chart.series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  for (double g : chart.guides) {
    y_lo = std::min(y_lo, g);
    y_hi = std::max(y_hi, g);
  }
  const Range x = Widened(x_lo, x_hi);
  Range y = Widened(chart.y_min.value_or(y_lo), chart.y_max.value_or(y_hi));
  if (!chart.y_min && !chart.y_max) {
    const double pad = 0.05 * (y.hi - y.lo);
    y = {y.lo - pad, y.hi + pad};
  }
  std::string out = Open(kHeight, chart.title);
  out += XAxis(x, kTop, kBottom, chart.x_label) + YAxis(y, kTop, kBottom, chart.y_label);
  for (double g : chart.guides) {
    const double py = kBottom - (g - y.lo) / (y.hi - y.lo) * (kBottom - kTop);
    out += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#555" stroke-dasharray="4 3"/>)",
                       kLeft, py, kRight, py);
  }
  std::vector<std::pair<std::string, std::string>> legend;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const std::string colour = kPalette[i % kPaletteSize];
    legend.emplace_back(chart.series[i].name, colour);
    out += SeriesSvg(Drawn(chart.series[i], x, y, kTop, kBottom), colour, chart.series[i].points);
  }
  return out + Frame(kTop, kBottom) + Legend(legend) + "</svg>";
}

std::string Chart(const StateTimeline& timeline) {
  constexpr double kHeight = 130, kBottom = 80;
  const size_t n = std::min(timeline.starts.size(), timeline.states.size());
  const double lo = n ? timeline.starts.front() : 0;
  const Range x = Widened(lo, std::max(lo, timeline.end));
  std::map<std::string, std::string> colour(timeline.colours.begin(), timeline.colours.end());
  std::vector<std::pair<std::string, std::string>> legend;
  for (size_t i = 0; i < n; ++i) {
    const std::string& s = timeline.states[i];
    if (std::none_of(legend.begin(), legend.end(), [&](const auto& e) { return e.first == s; })) {
      if (!colour.count(s)) colour[s] = kPalette[colour.size() % kPaletteSize];
      legend.emplace_back(s, colour[s]);
    }
  }
  std::string out = Open(kHeight, timeline.title);
  out += XAxis(x, kTop, kBottom, timeline.x_label);
  auto px = [&](double v) { return kLeft + (std::clamp(v, x.lo, x.hi) - x.lo) / (x.hi - x.lo) * (kRight - kLeft); };
  for (size_t i = 0; i < n; ++i) {
    const double a = px(timeline.starts[i]), b = px(i + 1 < n ? timeline.starts[i + 1] : timeline.end);
    // At least a pixel: a one-frame stop must show.
    out += fmt::format(R"(<rect x="{:.2f}" y="{}" width="{:.2f}" height="{}" fill="{}"><title>{}</title></rect>)", a,
                       kTop, std::max(1.0, b - a), kBottom - kTop, colour[timeline.states[i]],
                       EscapeHtml(timeline.states[i]));
  }
  return out + Frame(kTop, kBottom) + Legend(legend) + "</svg>";
}

std::string Chart(const BarChart& chart) {
  constexpr double kHeight = 290, kBottom = 240;
  const size_t n = std::min(chart.labels.size(), chart.values.size());
  double top = 0;
  for (size_t i = 0; i < n; ++i) top = std::max(top, chart.values[i]);
  const Range y = Widened(0, top * 1.05);
  std::string out = Open(kHeight, chart.title) + YAxis(y, kTop, kBottom, chart.y_label);
  const double slot = (kRight - kLeft) / std::max<size_t>(1, n);
  const size_t label_every = std::max<size_t>(1, static_cast<size_t>(std::ceil(n * 40.0 / (kRight - kLeft))));
  for (size_t i = 0; i < n; ++i) {
    const double h = chart.values[i] / (y.hi - y.lo) * (kBottom - kTop);
    const double x = kLeft + slot * static_cast<double>(i);
    out += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"><title>{}: {:g}</title></rect>)",
                       x + slot * 0.1, kBottom - h, slot * 0.8, h, kPalette[0], EscapeHtml(chart.labels[i]),
                       chart.values[i]);
    if (!chart.range && i % label_every == 0) out += Text(x + slot / 2, kBottom + 14, chart.labels[i]);
  }
  if (chart.range) out += XAxis(Widened(chart.range->first, chart.range->second), kBottom, kBottom + 3, chart.x_label);
  else out += Text((kLeft + kRight) / 2, kBottom + 32, chart.x_label);
  return out + Frame(kTop, kBottom) + "</svg>";
}

std::string Chart(const HeatMap& map) {
  const size_t rows = map.row_labels.size(), cols = map.column_labels.size();
  constexpr double kLabels = 120, kCellMax = 56;
  const double cell = std::min(kCellMax, (kWidth - kLabels - 16) / std::max<size_t>(1, cols));
  const double top = 28, left = kLabels;
  const double bottom = top + cell * static_cast<double>(rows);
  const double height = bottom + 100;
  std::string out = Open(height, map.title);
  out += Text(left + cell * static_cast<double>(cols) / 2, 16, map.column_title);
  for (size_t r = 0; r < rows; ++r) {
    double total = 0;
    for (size_t c = 0; c < cols && r < map.counts.size() && c < map.counts[r].size(); ++c) total += map.counts[r][c];
    const double y = top + cell * static_cast<double>(r);
    out += Text(left - 6, y + cell / 2 + 4, map.row_labels[r], "end");
    for (size_t c = 0; c < cols; ++c) {
      const double count = r < map.counts.size() && c < map.counts[r].size() ? map.counts[r][c] : 0;
      const double share = total > 0 ? count / total : 0;
      const double x = left + cell * static_cast<double>(c);
      out += fmt::format(
          R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}" fill-opacity="{:.3f}" stroke="#ccc">)"
          R"(<title>{} as {}: {:g}</title></rect>)",
          x, y, cell, cell, r == c ? kPalette[2] : kPalette[1], 0.08 + 0.92 * share, EscapeHtml(map.row_labels[r]),
          EscapeHtml(c < cols ? map.column_labels[c] : ""), count);
      if (total > 0) out += Text(x + cell / 2, y + cell / 2 + 4, fmt::format("{:.0f}%", 100 * share));
    }
  }
  for (size_t c = 0; c < cols; ++c) {
    const double x = left + cell * (static_cast<double>(c) + 0.5);
    out += Text(x, bottom + 12, map.column_labels[c], "end",
                fmt::format(R"t( transform="rotate(-40 {:.1f} {:.1f})")t", x, bottom + 12).c_str());
  }
  out += Text(14, (top + bottom) / 2, map.row_title, "middle",
              fmt::format(R"t( transform="rotate(-90 14 {:.1f})")t", (top + bottom) / 2).c_str());
  return out + "</svg>";
}

}  // namespace svg
}  // namespace agronav

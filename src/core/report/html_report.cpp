#include "agronav/html_report.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/image_io.hpp"
#include "svg_charts.hpp"

namespace agronav {
namespace {

// Nothing is fetched or run: pictures come embedded, styles inline.
constexpr const char* kPolicy = "default-src 'none'; img-src data:; style-src 'unsafe-inline'";

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 960px; color: #222; padding: 0 1em; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; }
table.summary th { background: #f2f2f2; }
figure { margin: 1em 0; } figcaption { font-size: 0.9em; color: #555; }
img { max-width: 100%; height: auto; }
)";

}  // namespace

std::string Base64(const std::vector<unsigned char>& bytes) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t left = std::min<size_t>(3, bytes.size() - i);
    unsigned v = static_cast<unsigned>(bytes[i]) << 16;
    if (left > 1) v |= static_cast<unsigned>(bytes[i + 1]) << 8;
    if (left > 2) v |= bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += left > 1 ? kAlphabet[(v >> 6) & 63] : '=';
    out += left > 2 ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::AddSummary(const std::vector<std::pair<std::string, std::string>>& rows) {
  summary_.insert(summary_.end(), rows.begin(), rows.end());
}

void HtmlReport::AddSection(const std::string& heading) { AddBlock("<h2>" + EscapeHtml(heading) + "</h2>"); }

void HtmlReport::AddText(const std::string& text) { AddBlock("<p>" + EscapeHtml(text) + "</p>"); }

void HtmlReport::AddLink(const std::string& text, const std::string& href) {
  AddBlock(fmt::format(R"(<p><a href="{}">{}</a></p>)", EscapeHtml(href), EscapeHtml(text)));
}

void HtmlReport::AddTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string html = "<table><tr>";
  for (const std::string& h : header) html += "<th>" + EscapeHtml(h) + "</th>";
  html += "</tr>";
  for (const auto& row : rows) {
    html += "<tr>";
    for (const std::string& cell : row) html += "<td>" + EscapeHtml(cell) + "</td>";
    html += "</tr>";
  }
  AddBlock(html + "</table>");
}

void HtmlReport::AddFigureBlock(const std::string& inner, const std::string& caption) {
  ++figures_;
  AddBlock("<figure>" + inner + "<figcaption>" + EscapeHtml(caption) + "</figcaption></figure>");
}

void HtmlReport::AddFigure(const LineChart& chart) { AddFigureBlock(svg::Chart(chart), chart.title); }
void HtmlReport::AddFigure(const StateTimeline& timeline) { AddFigureBlock(svg::Chart(timeline), timeline.title); }
void HtmlReport::AddFigure(const BarChart& chart) { AddFigureBlock(svg::Chart(chart), chart.title); }
void HtmlReport::AddFigure(const HeatMap& map) { AddFigureBlock(svg::Chart(map), map.title); }

void HtmlReport::AddPicture(const cv::Mat& bgr, const std::string& caption, int max_width) {
  cv::Mat picture = bgr;
  if (picture.cols > max_width) {
    const double scale = static_cast<double>(max_width) / picture.cols;
    cv::resize(bgr, picture, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", picture, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
  AddFigureBlock(fmt::format(R"(<img src="data:image/jpeg;base64,{}" width="{}" height="{}" alt="{}">)", Base64(jpeg),
                             picture.cols, picture.rows, EscapeHtml(caption)),
                 caption);
}

std::string HtmlReport::Html() const {
  std::string html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"{}\">\n<title>{}</title>\n<style>{}</style></head>\n"
      "<body>\n<h1>{}</h1>\n",
      kPolicy, EscapeHtml(title_), kStyle, EscapeHtml(title_));
  if (!summary_.empty()) {
    html += "<table class=\"summary\">";
    for (const auto& [key, value] : summary_)
      html += "<tr><th>" + EscapeHtml(key) + "</th><td>" + EscapeHtml(value) + "</td></tr>";
    html += "</table>\n";
  }
  for (const std::string& block : body_) html += block + "\n";
  return html + "</body></html>\n";
}

void HtmlReport::Write(const std::string& path) const { WriteTextAtomic(path, Html()); }

}  // namespace agronav

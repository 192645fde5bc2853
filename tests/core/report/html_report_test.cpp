#include "agronav/html_report.hpp"

#include <cmath>
#include <filesystem>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"

namespace agronav {
namespace {
using test::Occurrences;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// An independent decoder for the round trip.
std::vector<unsigned char> FromBase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<unsigned>(alphabet.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<unsigned char>((bits >> count) & 0xff));
    }
  }
  return out;
}

std::vector<unsigned char> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

// The vertices of the first <path d="..."> in an SVG.
std::vector<std::pair<double, double>> PathVertices(const std::string& svg) {
  std::vector<std::pair<double, double>> out;
  const size_t at = svg.find("<path d=\"");
  if (at == std::string::npos) return out;
  const std::string d = svg.substr(at + 9, svg.find('"', at + 9) - at - 9);
  const std::regex vertex(R"([ML](-?[0-9.]+),(-?[0-9.]+))");
  for (auto it = std::sregex_iterator(d.begin(), d.end(), vertex); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  return out;
}

TEST(Base64, MatchesTheRfc4648TestVectors) {
  EXPECT_EQ(Base64(Bytes("")), "");
  EXPECT_EQ(Base64(Bytes("f")), "Zg==");
  EXPECT_EQ(Base64(Bytes("fo")), "Zm8=");
  EXPECT_EQ(Base64(Bytes("foo")), "Zm9v");
  EXPECT_EQ(Base64(Bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(Base64(Bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(Base64(Bytes("foobar")), "Zm9vYmFy");
  const std::vector<unsigned char> all = {0, 255, 128, 7, 63, 64, 250};
  EXPECT_EQ(FromBase64(Base64(all)), all);
}

TEST(EscapeHtml, EscapesWhatCouldOpenATagOrCloseAnAttribute) {
  EXPECT_EQ(EscapeHtml(R"(<a href="x">&'y'</a>)"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;y&#39;&lt;/a&gt;");
  EXPECT_EQ(EscapeHtml("field 3, row 7"), "field 3, row 7");
}

TEST(AxisTicks, AreRoundStepsInsideTheRange) {
  EXPECT_THAT(AxisTicks(-3, 7, 5), ElementsAre(-2, 0, 2, 4, 6));
  const std::vector<double> unit = AxisTicks(0, 1, 5);
  ASSERT_EQ(unit.size(), 6u);
  for (size_t i = 0; i < unit.size(); ++i) EXPECT_NEAR(unit[i], 0.2 * static_cast<double>(i), 1e-12);
  const std::vector<double> inner = AxisTicks(0.13, 0.87, 5);  // rough step 0.148 -> 0.2
  ASSERT_EQ(inner.size(), 4u);
  EXPECT_NEAR(inner.front(), 0.2, 1e-12);
  EXPECT_NEAR(inner.back(), 0.8, 1e-12);
  EXPECT_THAT(AxisTicks(3, 3), ElementsAre(3));
  EXPECT_THAT(AxisTicks(5, 1, 2), ElementsAre(2, 4));  // reversed bounds are the same range
  EXPECT_TRUE(AxisTicks(0, NAN).empty());
}

TEST(Histogram, CountsEachValueOnceAndLeavesOutNaN) {
  const BarChart h = Histogram({1, 2, 2, 3, 3, 3, 5, NAN}, 4, "t", "x");
  EXPECT_THAT(h.values, ElementsAre(1, 2, 3, 1));  // bins of 1 over [1, 5]; 5 falls in the last
  EXPECT_THAT(h.labels, ElementsAre("1", "2", "3", "4"));
  ASSERT_TRUE(h.range.has_value());
  EXPECT_EQ(h.range->first, 1);
  EXPECT_EQ(h.range->second, 5);
  EXPECT_TRUE(Histogram({NAN}, 4, "t", "x").values.empty());
}

TEST(HtmlReport, APageIsSelfContainedWithTheSummaryFirst) {
  HtmlReport page("run <field>");
  page.AddSection("Figures");
  page.AddFigure(LineChart{"offset", "t", "y", {{"a", {0, 1, 2}, {0, 1, 0}}}, {}, {}, {0}});
  page.AddSummary({{"frames", "3"}, {"source", "a&b"}});
  const std::string html = page.Html();
  EXPECT_THAT(html, HasSubstr("Content-Security-Policy"));
  EXPECT_THAT(html, HasSubstr("default-src 'none'"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, HasSubstr("<title>run &lt;field&gt;</title>"));
  EXPECT_THAT(html, HasSubstr("<td>a&amp;b</td>"));
  EXPECT_LT(html.find("class=\"summary\""), html.find("<h2>Figures</h2>"));
  EXPECT_EQ(page.figures(), 1);
  EXPECT_EQ(Occurrences(html, "<figure>"), 1);
}

TEST(HtmlReport, APictureIsEmbeddedAsAJpegOfAtMostTheWidthAsked) {
  cv::Mat picture(300, 1000, CV_8UC3, cv::Scalar(20, 160, 40));
  HtmlReport page("p");
  page.AddPicture(picture, "frame 1", 500);
  const std::string html = page.Html();
  const std::string marker = "data:image/jpeg;base64,";
  const size_t at = html.find(marker);
  ASSERT_NE(at, std::string::npos);
  const std::string data = html.substr(at + marker.size(), html.find('"', at) - at - marker.size());
  const cv::Mat decoded = cv::imdecode(FromBase64(data), cv::IMREAD_COLOR);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(decoded.cols, 500);
  EXPECT_EQ(decoded.rows, 150);
  EXPECT_NEAR(decoded.at<cv::Vec3b>(75, 250)[1], 160, 4);
  EXPECT_THAT(html, HasSubstr(R"(width="500" height="150")"));
}

TEST(LineChart, ANaNBreaksTheLine) {
  HtmlReport page("p");
  page.AddFigure(LineChart{"c", "x", "y", {{"s", {0, 1, 2, 3, 4}, {0, 1, NAN, 3, 4}}}, {}, {}, {}});
  const std::string html = page.Html();
  const std::string d = html.substr(html.find("<path d=\""), 200);
  EXPECT_EQ(Occurrences(d.substr(0, d.find("\" ")), "M"), 2);
  EXPECT_EQ(PathVertices(html).size(), 4u);
}

TEST(LineChart, ALongSeriesKeepsItsSpikeWithFewVertices) {
  ChartSeries s{"offset", {}, {}};
  for (int i = 0; i < 100000; ++i) {
    s.x.push_back(i);
    s.y.push_back(i == 61234 ? 10.0 : 0.0);
  }
  HtmlReport page("p");
  page.AddFigure(LineChart{"c", "x", "y", {s}, {}, {}, {}});
  const auto vertices = PathVertices(page.Html());
  ASSERT_FALSE(vertices.empty());
  EXPECT_LT(vertices.size(), 2 * 641u + 2);  // two per pixel column at most
  double highest = 1e9;
  for (const auto& v : vertices) highest = std::min(highest, v.second);
  // y range [0, 10] padded by 5%: 10 draws at 240 - 200 * 10.5 / 11.
  EXPECT_NEAR(highest, 240 - 200 * 10.5 / 11, 0.06);
}

TEST(StateTimeline, AOneFrameStopStillShows) {
  StateTimeline t{"state", "t", {0, 10, 10.01}, {"follow", "stop", "follow"}, 100, {{"stop", "#d62728"}}};
  HtmlReport page("p");
  page.AddFigure(t);
  const std::string html = page.Html();
  const std::regex stop_rect(R"re(<rect x="[0-9.]+" y="[0-9.]+" width="([0-9.]+)"[^>]*fill="#d62728"><title>stop)re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, stop_rect));
  EXPECT_GE(std::stod(m[1]), 1.0);
  EXPECT_EQ(Occurrences(html, "<title>follow</title>"), 2);
}

TEST(HeatMap, ShadesEachRowByItsShare) {
  HeatMap map{"confusion", "truth", "prediction", {"soil", "vegetation"}, {"soil", "vegetation"}, {{3, 1}, {0, 4}}};
  HtmlReport page("p");
  page.AddFigure(map);
  const std::string html = page.Html();
  EXPECT_THAT(html, HasSubstr(">75%<"));
  EXPECT_THAT(html, HasSubstr(">25%<"));
  EXPECT_THAT(html, HasSubstr(">100%<"));
  EXPECT_THAT(html, HasSubstr(">0%<"));
  EXPECT_THAT(html, HasSubstr("<title>soil as vegetation: 1</title>"));
}

TEST(HtmlReport, WritesTheFileWhole) {
  const std::string dir = test::ScratchDir();
  HtmlReport page("p");
  page.AddText("x");
  page.Write(dir + "/report.html");
  EXPECT_TRUE(std::filesystem::exists(dir + "/report.html"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.html.partial"));
  EXPECT_THROW(page.Write(dir + "/missing/report.html"), OutputError);
}

}  // namespace
}  // namespace agronav

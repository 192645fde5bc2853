#include "tools/train/training_log.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace {

void Polyline(cv::Mat& canvas, const std::vector<cv::Point2d>& points, const cv::Scalar& colour) {
  std::vector<cv::Point> pixels;
  for (const auto& p : points) pixels.emplace_back(static_cast<int>(p.x), static_cast<int>(p.y));
  if (pixels.size() >= 2) cv::polylines(canvas, pixels, false, colour, 2, cv::LINE_AA);
  for (const auto& p : pixels) cv::circle(canvas, p, 2, colour, cv::FILLED, cv::LINE_AA);
}

}  // namespace

void WriteTrainingLog(const std::vector<TrainingLogRow>& rows, const std::string& metric_name, const std::string& csv,
                      const std::string& png) {
  std::string text = "iteration,stage,loss,lr,images_per_second," + metric_name + "\n";
  for (const TrainingLogRow& r : rows)
    text += fmt::format("{},{},{:.6f},{:.8f},{:.3f},{}\n", r.iteration, r.stage, r.loss, r.lr, r.images_per_second,
                        r.validation < 0 ? std::string() : fmt::format("{:.6f}", r.validation));
  WriteTextAtomic(csv, text);

  const int w = 900, h = 420, left = 70, right = 70, top = 40, bottom = 50;
  cv::Mat canvas(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int max_it = rows.empty() ? 1 : std::max(1, rows.back().iteration);
  double max_loss = 1e-9;
  for (const TrainingLogRow& r : rows) max_loss = std::max(max_loss, r.loss);
  auto x_of = [&](int it) { return left + (w - left - right) * static_cast<double>(it) / max_it; };
  auto y_loss = [&](double v) { return top + (h - top - bottom) * (1 - v / max_loss); };
  auto y_metric = [&](double v) { return top + (h - top - bottom) * (1 - v); };
  cv::rectangle(canvas, cv::Point(left, top), cv::Point(w - right, h - bottom), cv::Scalar(180, 180, 180), 1);
  std::vector<cv::Point2d> loss, metric;
  for (const TrainingLogRow& r : rows) {
    loss.emplace_back(x_of(r.iteration), y_loss(r.loss));
    if (r.validation >= 0) metric.emplace_back(x_of(r.iteration), y_metric(r.validation));
  }
  Polyline(canvas, loss, cv::Scalar(200, 80, 30));
  Polyline(canvas, metric, cv::Scalar(30, 140, 30));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(canvas, fmt::format("loss (max {:.3f})", max_loss), cv::Point(left, 25), font, 0.55, cv::Scalar(200, 80, 30), 1, cv::LINE_AA);
  cv::putText(canvas, metric_name + " (0..1)", cv::Point(w - right - 150, 25), font, 0.55, cv::Scalar(30, 140, 30), 1, cv::LINE_AA);
  cv::putText(canvas, "iteration", cv::Point(w / 2 - 40, h - 15), font, 0.5, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  for (int i = 0; i <= 4; ++i) {
    const int it = max_it * i / 4;
    cv::putText(canvas, std::to_string(it), cv::Point(static_cast<int>(x_of(it)) - 10, h - bottom + 18), font, 0.42,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(canvas, fmt::format("{:.2f}", i / 4.0), cv::Point(w - right + 6, static_cast<int>(y_metric(i / 4.0)) + 4),
                font, 0.42, cv::Scalar(30, 140, 30), 1, cv::LINE_AA);
  }
  WriteImageAtomic(png, canvas);
}

std::vector<TrainingLogRow> ReadTrainingLog(const std::string& csv) {
  std::vector<TrainingLogRow> rows;
  std::ifstream in(csv);
  if (!in) return rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string cell[6];
    for (auto& c : cell) std::getline(fields, c, ',');
    try {
      TrainingLogRow r;
      r.iteration = std::stoi(cell[0]);
      r.stage = cell[1];
      r.loss = std::stod(cell[2]);
      r.lr = std::stod(cell[3]);
      r.images_per_second = std::stod(cell[4]);
      r.validation = cell[5].empty() ? -1 : std::stod(cell[5]);
      rows.push_back(r);
    } catch (const std::exception&) {
      throw InputError(csv + ": malformed log line '" + line + "'");
    }
  }
  return rows;
}

}  // namespace agronav

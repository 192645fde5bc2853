// Rows of the ground's structure: the vanishing point on the horizon whose
// rays line the structure mask up best, then the densest rays through it.
// A ray is parameterized by its x at the image's bottom row, so that rows
// equally spaced on the ground are (for a level camera) equally spaced here.
#include <algorithm>
#include <cmath>
#include <vector>

#include "agronav/horizon.hpp"
#include "agronav/structure_rows.hpp"

namespace agronav {
namespace {

constexpr int kSampledRows = 48;      // image rows a ray is read on
constexpr double kNearestDepth = 0.25;  // rays are read from this share of the ground's height below the horizon
constexpr double kMinInside = 0.4;    // a ray counts where this share of its samples is inside the image
constexpr int kCoarsePoints = 41, kFinePoints = 21;
constexpr double kLocalWindow = 0.06;  // of the width: the neighbourhood a ray's density is compared with

struct Rays {
  double step = 1;               // between rays, bottom-row pixels
  double first = 0;              // x of the first ray at the bottom row
  std::vector<double> density;   // share of marked samples; NaN where too little of the ray is inside
};

Rays ReadRays(const cv::Mat& mask, double x_v, double y_v, const std::vector<int>& rows) {
  Rays rays;
  rays.step = std::max(1.0, mask.cols / 320.0);
  rays.first = -0.5 * mask.cols;
  const int count = static_cast<int>(2 * mask.cols / rays.step);
  rays.density.assign(count, std::nan(""));
  const double bottom = mask.rows - 1;
  // Where each row lies between the point (0) and the bottom (1): once per point.
  std::vector<double> along;
  std::vector<const std::uint8_t*> pixels;
  for (int y : rows) {
    along.push_back((y - y_v) / (bottom - y_v));
    pixels.push_back(mask.ptr<std::uint8_t>(y));
  }
  for (int i = 0; i < count; ++i) {
    const double x_b = rays.first + i * rays.step;
    int inside = 0, marked = 0;
    for (size_t r = 0; r < rows.size(); ++r) {
      const int u = static_cast<int>(std::floor(x_v + (x_b - x_v) * along[r] + 0.5));
      if (u < 0 || u >= mask.cols) continue;
      ++inside;
      marked += pixels[r][u] != 0;
    }
    if (inside >= kMinInside * rows.size()) rays.density[i] = double(marked) / inside;
  }
  return rays;
}

// Each ray's density less the mean of its neighbours' within the window
// (NaN where there is no ray or no neighbour).
std::vector<double> LocalContrast(const Rays& rays, int half) {
  const int n = static_cast<int>(rays.density.size());
  std::vector<double> sum(n + 1, 0), count(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    const bool valid = !std::isnan(rays.density[i]);
    sum[i + 1] = sum[i] + (valid ? rays.density[i] : 0);
    count[i + 1] = count[i] + valid;
  }
  std::vector<double> contrast(n, std::nan(""));
  for (int i = 0; i < n; ++i) {
    if (std::isnan(rays.density[i])) continue;
    const int a = std::max(0, i - half), b = std::min(n, i + half + 1);
    if (count[b] - count[a] < 2) continue;
    contrast[i] = rays.density[i] - (sum[b] - sum[a]) / (count[b] - count[a]);
  }
  return contrast;
}

// How well a point lines the structure up: the spread of the rays' local
// contrast (aligned rays alternate between dense and sparse; others blur).
double Alignment(const std::vector<double>& contrast) {
  double sum = 0, squares = 0;
  int n = 0;
  for (double c : contrast)
    if (!std::isnan(c)) sum += c, squares += c * c, ++n;
  if (n < 8) return 0;
  const double mean = sum / n;
  return squares / n - mean * mean;
}

// The rows' spacing (in rays) where the contrast repeats best, searched
// between `shortest` and a third of the rays' span: a ridge's crest and its
// two shoulders are nearer than a spacing, and must not count as rows.
int Period(const std::vector<double>& contrast, int shortest) {
  const int n = static_cast<int>(contrast.size());
  int best_lag = shortest;
  double best = -1;
  for (int lag = shortest; lag < n / 6; ++lag) {
    double sum = 0;
    int count = 0;
    for (int i = 0; i + lag < n; ++i)
      if (!std::isnan(contrast[i]) && !std::isnan(contrast[i + lag])) sum += contrast[i] * contrast[i + lag], ++count;
    if (count > 8 && sum / count > best) best = sum / count, best_lag = lag;
  }
  return best_lag;
}

}  // namespace

std::vector<ScoredLine> DetectStructureRows(const cv::Mat& bgr, const Line& horizon, const StructureRowOptions& options) {
  const cv::Mat mask = StructureMask(bgr, horizon, options);
  const double width = mask.cols, bottom = mask.rows - 1;
  const double centre_horizon = HorizonRowAt(horizon, 0.5 * (width - 1));
  const double ground = bottom - centre_horizon;
  if (ground < 8) return {};
  std::vector<int> rows;
  const double nearest = std::max(kNearestDepth, options.skip_fraction);
  for (int i = 0; i < kSampledRows; ++i)
    rows.push_back(static_cast<int>(std::lround(centre_horizon + ground * (nearest + (1 - nearest) * i / (kSampledRows - 1.0)))));
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());

  const int half = std::max(2, static_cast<int>(kLocalWindow * width / std::max(1.0, width / 320.0)));
  auto score = [&](double x_v) { return Alignment(LocalContrast(ReadRays(mask, x_v, HorizonRowAt(horizon, x_v), rows), half)); };
  // The vanishing point along the horizon, coarse then fine.
  const double coarse = 2 * width / (kCoarsePoints - 1);
  double best_x = 0, best = -1;
  std::vector<double> scores;
  for (int i = 0; i < kCoarsePoints; ++i) {
    const double x = -0.5 * width + i * coarse, s = score(x);
    scores.push_back(s);
    if (s > best) best = s, best_x = x;
  }
  std::nth_element(scores.begin(), scores.begin() + scores.size() / 2, scores.end());
  if (!(best > options.min_alignment_gain * scores[scores.size() / 2])) return {};
  const double around = best_x;
  for (int i = 0; i < kFinePoints; ++i)
    if (const double x = around - coarse + 2 * coarse * i / (kFinePoints - 1), s = score(x); s > best) best = s, best_x = x;
  if (best <= 0) return {};

  const double y_v = HorizonRowAt(horizon, best_x);
  const Rays rays = ReadRays(mask, best_x, y_v, rows);
  const std::vector<double> contrast = LocalContrast(rays, half);
  // Rows: rays denser than their neighbourhood, strongest first, apart.
  std::vector<int> peaks;
  for (int i = 1; i + 1 < static_cast<int>(contrast.size()); ++i)
    if (contrast[i] >= options.row_contrast && !(contrast[i] < contrast[i - 1]) && !(contrast[i] < contrast[i + 1]))
      peaks.push_back(i);
  std::sort(peaks.begin(), peaks.end(), [&](int a, int b) { return contrast[a] > contrast[b]; });
  const int shortest = std::max(1, static_cast<int>(options.min_separation_fraction * width / rays.step));
  const double separation = std::max(options.min_separation_fraction * width, 0.6 * Period(contrast, shortest) * rays.step);
  std::vector<ScoredLine> lines;
  std::vector<double> kept;
  for (int i : peaks) {
    if (static_cast<int>(lines.size()) >= options.max_rows) break;
    const double x_b = rays.first + i * rays.step;
    if (std::any_of(kept.begin(), kept.end(), [&](double k) { return std::abs(k - x_b) < separation; })) continue;
    if (auto line = ClipToImage(Line{{best_x, y_v}, {x_b, bottom}}, {mask.cols, mask.rows})) {
      kept.push_back(x_b);
      lines.push_back({*line, contrast[i], {}});
    }
  }
  if (static_cast<int>(lines.size()) < options.min_rows) return {};
  return lines;
}

}  // namespace agronav

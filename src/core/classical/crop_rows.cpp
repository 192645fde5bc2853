// Crop rows by voting: every straight line through the search region is
// scored by how much denser in vegetation it is than its rows' mean.
// A line is parameterized by its x at the top (x_t) and at the bottom (x_b) of
// the region, which keeps the search to near-vertical lines and makes the
// score an exact mean over the region's rows.
//
// Rows are parallel on the ground, so in the image they share a vanishing
// point (at infinity for a camera looking straight down). Lines through one
// point (x_v, y_v) satisfy x_t = a + c * x_b with c = (y_t - y_v) / (y_b - y_v):
// a straight line in the (x_b, x_t) vote space. So the strongest peaks fix
// that line (a RANSAC over pairs), and rows are then read off along it, each
// allowed a small deviation for rows that are not quite straight.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "agronav/classical.hpp"
#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr double kRadPerDeg = 0.017453292519943295;
constexpr int kMaxSampledRows = 32;
// A line is scored where it is inside the image, on at least this share of the rows.
constexpr double kMinInsideShare = 0.4;
constexpr size_t kMaxPeaks = 40;
constexpr double kMinProminence = 0.06;

struct Candidate {
  double x_top;     // x at row y_top, working pixels
  double x_bottom;  // x at row y_bottom
  double score;
};

// Mean |x_a(y) - x_b(y)| over the region for two lines given by their
// differences a (top) and b (bottom): the integral of |a + (b - a) t|.
double MeanSeparation(double a, double b) {
  if ((a >= 0) == (b >= 0)) return 0.5 * (std::abs(a) + std::abs(b));
  return 0.5 * (a * a + b * b) / (std::abs(a) + std::abs(b));
}

bool CrossInside(const Candidate& p, const Candidate& q) {
  return (p.x_top - q.x_top) * (p.x_bottom - q.x_bottom) < 0;
}

// Greedy selection from candidates sorted by score: rows are apart and never
// cross inside the region.
std::vector<Candidate> SelectDistinct(const std::vector<Candidate>& sorted, double min_separation, size_t max_count) {
  std::vector<Candidate> kept;
  for (const Candidate& c : sorted) {
    if (kept.size() >= max_count) break;
    const bool distinct = std::all_of(kept.begin(), kept.end(), [&](const Candidate& r) {
      return MeanSeparation(c.x_top - r.x_top, c.x_bottom - r.x_bottom) >= min_separation && !CrossInside(c, r);
    });
    if (distinct) kept.push_back(c);
  }
  return kept;
}

// x_t = a + c * x_b: the lines through one vanishing point (c in [0, 1) for a
// point above the region, c = 1 for parallel rows).
struct VanishingConstraint {
  double a;
  double c;
};

// Indices of local maxima of the profile's scores that reach `floor` and
// rise at least `prominence` above the lowest point between them and the
// nearest higher maximum on each side.
std::vector<int> ProminentMaxima(const std::vector<Candidate>& profile, double floor, double prominence) {
  const int n = static_cast<int>(profile.size());
  std::vector<int> maxima;
  for (int i = 0; i < n; ++i) {
    const double v = profile[i].score;
    if (v < floor) continue;
    if ((i > 0 && profile[i - 1].score > v) || (i + 1 < n && profile[i + 1].score >= v)) continue;
    double left_min = v, right_min = v;
    for (int j = i - 1; j >= 0 && profile[j].score <= v; --j) left_min = std::min(left_min, profile[j].score);
    for (int j = i + 1; j < n && profile[j].score <= v; ++j) right_min = std::min(right_min, profile[j].score);
    if (v - std::max(left_min, right_min) >= prominence) maxima.push_back(i);
  }
  return maxima;
}

// The constraint with the largest total peak score within `tolerance`, from
// every pair of distinct peaks; nothing when fewer than two peaks agree.
std::optional<VanishingConstraint> FitVanishingConstraint(const std::vector<Candidate>& peaks, double min_separation,
                                                          double tolerance) {
  std::optional<VanishingConstraint> best;
  double best_support = 0;
  for (size_t i = 0; i < peaks.size(); ++i) {
    for (size_t j = i + 1; j < peaks.size(); ++j) {
      const double dxb = peaks[j].x_bottom - peaks[i].x_bottom;
      if (std::abs(dxb) < min_separation) continue;
      const double c = (peaks[j].x_top - peaks[i].x_top) / dxb;
      if (c < 0.05 || c > 1.1) continue;  // the point would lie inside or below the region
      const double a = peaks[i].x_top - c * peaks[i].x_bottom;
      double support = 0;
      int inliers = 0;
      for (const Candidate& p : peaks) {
        if (std::abs(p.x_top - (a + c * p.x_bottom)) <= tolerance) {
          support += p.score;
          ++inliers;
        }
      }
      if (inliers >= 2 && support > best_support) {
        best_support = support;
        best = VanishingConstraint{a, c};
      }
    }
  }
  return best;
}

}  // namespace

void RowDetectorOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw ConfigError("rows." + field + " = " + std::to_string(value) + ": must be " + rule);
  };
  if (!(roi_top_fraction >= 0 && roi_top_fraction < 0.9)) fail("roi_top_fraction", roi_top_fraction, "in [0, 0.9)");
  if (working_width < 32) fail("working_width", working_width, ">= 32");
  if (!(smoothing_fraction >= 0 && smoothing_fraction < 0.2))
    fail("smoothing_fraction", smoothing_fraction, "in [0, 0.2)");
  if (!(min_contrast > 0 && min_contrast < 1)) fail("min_contrast", min_contrast, "in (0, 1)");
  if (!(min_separation_fraction > 0 && min_separation_fraction < 1))
    fail("min_separation_fraction", min_separation_fraction, "in (0, 1)");
  if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) fail("max_tilt_deg", max_tilt_deg, "in (0, 90)");
  if (max_rows < 1) fail("max_rows", max_rows, ">= 1");
}

std::vector<ScoredLine> DetectCropRows(const cv::Mat& vegetation, const RowDetectorOptions& options) {
  assert(vegetation.type() == CV_8UC1);
  const double scale = std::min(1.0, static_cast<double>(options.working_width) / vegetation.cols);
  const int w = std::max(8, static_cast<int>(std::lround(vegetation.cols * scale)));
  const int h = std::max(8, static_cast<int>(std::lround(vegetation.rows * scale)));
  cv::Mat density;
  cv::Mat binary = vegetation != 0;
  binary.convertTo(density, CV_32F, 1.0 / 255);
  cv::resize(density, density, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  if (const double sigma = options.smoothing_fraction * w; sigma > 0.3) {
    const int k = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
    cv::GaussianBlur(density, density, cv::Size(k, 1), sigma, 0, cv::BORDER_REFLECT_101);
  }

  // Contrast profile of each sampled row: density minus the row's mean.
  const int y_top = static_cast<int>(options.roi_top_fraction * h);
  const int y_bottom = h - 1;
  const int span = y_bottom - y_top;
  if (span < 2) return {};
  const int n_rows = std::min(kMaxSampledRows, span + 1);
  std::vector<double> t(n_rows);
  std::vector<std::vector<float>> contrast(n_rows, std::vector<float>(w));
  for (int i = 0; i < n_rows; ++i) {
    t[i] = static_cast<double>(i) / (n_rows - 1);
    const int y = y_top + static_cast<int>(std::lround(t[i] * span));
    const float* row = density.ptr<float>(y);
    const double mean = cv::mean(density.row(y))[0];
    for (int x = 0; x < w; ++x) contrast[i][x] = static_cast<float>(row[x] - mean);
  }

  // Vote over x_t in [-w/2, 3w/2) and x_b wider still: side rows of a
  // forward camera leave the image through its sides and meet the bottom row
  // far outside it.
  const double step = std::max(1.0, w / 128.0);
  const double max_shift = std::tan(options.max_tilt_deg * kRadPerDeg) * span;
  const double xt0 = -0.5 * w;
  const double xb0 = xt0 - std::min(max_shift, 1.0 * w);
  const int n_t = static_cast<int>(2.0 * w / step);
  const int n_b = static_cast<int>((2.0 * w + 2 * (xt0 - xb0)) / step);
  std::vector<float> votes(static_cast<size_t>(n_t) * n_b, -1.0f);
  for (int it = 0; it < n_t; ++it) {
    const double xt = xt0 + it * step;
    for (int ib = 0; ib < n_b; ++ib) {
      const double xb = xb0 + ib * step;
      if (std::abs(xb - xt) > max_shift) continue;
      double sum = 0;
      int inside = 0;
      for (int i = 0; i < n_rows; ++i) {
        const int x = static_cast<int>(std::lround(xt + (xb - xt) * t[i]));
        if (x < 0 || x >= w) continue;
        sum += contrast[i][x];
        ++inside;
      }
      if (inside >= kMinInsideShare * n_rows) votes[static_cast<size_t>(it) * n_b + ib] = static_cast<float>(sum / inside);
    }
  }

  auto vote = [&](int it, int ib) {
    if (it < 0 || ib < 0 || it >= n_t || ib >= n_b) return -1.0f;
    return votes[static_cast<size_t>(it) * n_b + ib];
  };

  // Local maxima above the contrast floor, strongest first.
  std::vector<Candidate> peaks;
  for (int it = 0; it < n_t; ++it) {
    for (int ib = 0; ib < n_b; ++ib) {
      const float v = vote(it, ib);
      if (v < options.min_contrast) continue;
      bool is_max = true;
      for (int dt = -1; dt <= 1 && is_max; ++dt)
        for (int db = -1; db <= 1 && is_max; ++db)
          if ((dt || db) && vote(it + dt, ib + db) > v) is_max = false;
      if (is_max) peaks.push_back({xt0 + it * step, xb0 + ib * step, v});
    }
  }
  std::sort(peaks.begin(), peaks.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });

  const double min_separation = options.min_separation_fraction * w;
  const double tolerance = 2 * step + 0.015 * w;
  peaks = SelectDistinct(peaks, min_separation, static_cast<size_t>(kMaxPeaks));
  std::vector<Candidate> candidates = peaks;
  if (const auto constraint = FitVanishingConstraint(peaks, min_separation, tolerance)) {
    // Read rows off the constraint line: the best x_t near a + c * x_b gives
    // a profile over x_b whose prominent local maxima are the rows.
    const int reach = static_cast<int>(std::ceil(tolerance / step));
    std::vector<Candidate> profile(n_b);
    for (int ib = 0; ib < n_b; ++ib) {
      const double xb = xb0 + ib * step;
      const int it0 = static_cast<int>(std::lround((constraint->a + constraint->c * xb - xt0) / step));
      profile[ib] = {0, xb, -1.0};
      for (int it = it0 - reach; it <= it0 + reach; ++it)
        if (vote(it, ib) > profile[ib].score) profile[ib] = {xt0 + it * step, xb, vote(it, ib)};
    }
    candidates.clear();
    for (int ib : ProminentMaxima(profile, options.min_contrast, kMinProminence)) candidates.push_back(profile[ib]);
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  }

  const std::vector<Candidate> rows = SelectDistinct(candidates, min_separation, options.max_rows);

  // Back to the input's pixels (pixel centres map onto pixel centres).
  const ImageSize size{vegetation.cols, vegetation.rows};
  auto to_input = [&](double v) { return (v + 0.5) / scale - 0.5; };
  std::vector<ScoredLine> lines;
  for (const Candidate& r : rows) {
    const Line segment{{to_input(r.x_top), to_input(y_top)}, {to_input(r.x_bottom), to_input(y_bottom)}};
    if (auto clipped = ClipToImage(segment, size)) lines.push_back({*clipped, r.score, {}});
  }
  return lines;
}

}  // namespace agronav

#include <algorithm>
#include <cmath>
#include <functional>

#include "agronav/tools/metrics.hpp"

namespace agronav {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Tau(int k) { return (k + 1) / 100.0; }

bool Degenerate(const Line& l) { return l.p1.x == l.p2.x && l.p1.y == l.p2.y; }

// The DHT protocol's frame: endpoints scaled (non-uniformly) to 400x400.
Line To400(const Line& l, ImageSize size) {
  const double sx = 400.0 / size.width, sy = 400.0 / size.height;
  return {{l.p1.x * sx, l.p1.y * sy}, {l.p2.x * sx, l.p2.y * sy}};
}

}  // namespace

double EaScore(const Line& a, const Line& b, ImageSize frame) {
  const double diff = std::abs(DirectionAngle(a) - DirectionAngle(b));
  const double dtheta = std::min(diff, kPi - diff);
  const double s_theta = std::max(0.0, 1 - dtheta / (kPi / 2));
  const double mx = 0.5 * (a.p1.x + a.p2.x) - 0.5 * (b.p1.x + b.p2.x);
  const double my = 0.5 * (a.p1.y + a.p2.y) - 0.5 * (b.p1.y + b.p2.y);
  const double d = std::hypot(mx, my) / std::max(frame.width, frame.height);
  const double s_d = std::max(0.0, 1 - d);
  return (s_theta * s_d) * (s_theta * s_d);
}

int MaximumMatching(const std::vector<std::vector<char>>& edges) {
  // Kuhn's augmenting paths: O(V E), ample for the few lines per image.
  const size_t rows = edges.size();
  const size_t cols = rows ? edges[0].size() : 0;
  std::vector<int> match_of_col(cols, -1);
  std::vector<char> seen;
  std::function<bool(size_t)> augment = [&](size_t i) {
    for (size_t j = 0; j < cols; ++j) {
      if (!edges[i][j] || seen[j]) continue;
      seen[j] = 1;
      if (match_of_col[j] < 0 || augment(static_cast<size_t>(match_of_col[j]))) {
        match_of_col[j] = static_cast<int>(i);
        return true;
      }
    }
    return false;
  };
  int matched = 0;
  for (size_t i = 0; i < rows; ++i) {
    seen.assign(cols, 0);
    matched += augment(i);
  }
  return matched;
}

void LineCounts::Merge(const LineCounts& other) {
  for (int k = 0; k < kEaThresholds; ++k) {
    tp[k] += other.tp[k];
    fp[k] += other.fp[k];
    fn[k] += other.fn[k];
  }
}

LineCounts CountLineMatches(const std::vector<Line>& predicted, const std::vector<Line>& truth, ImageSize size,
                            const EaOptions& options) {
  std::vector<Line> p, g;
  for (const Line& l : predicted)
    if (!Degenerate(l)) p.push_back(options.frame400 ? To400(l, size) : l);
  for (const Line& l : truth)
    if (!Degenerate(l)) g.push_back(options.frame400 ? To400(l, size) : l);
  const ImageSize frame = options.frame400 ? ImageSize{400, 400} : size;

  std::vector<std::vector<double>> score(p.size(), std::vector<double>(g.size()));
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < g.size(); ++j) score[i][j] = EaScore(p[i], g[j], frame);

  LineCounts counts;
  std::vector<std::vector<char>> edges(p.size(), std::vector<char>(g.size()));
  for (int k = 0; k < kEaThresholds; ++k) {
    for (size_t i = 0; i < p.size(); ++i)
      for (size_t j = 0; j < g.size(); ++j) edges[i][j] = score[i][j] >= Tau(k);
    const int tp = MaximumMatching(edges);
    counts.tp[k] = tp;
    counts.fp[k] = static_cast<long long>(p.size()) - tp;
    counts.fn[k] = static_cast<long long>(g.size()) - tp;
  }
  return counts;
}

LineMetrics LineMetricsFrom(const LineCounts& c) {
  LineMetrics m;
  for (int k = 0; k < kEaThresholds; ++k) {
    const double tp = static_cast<double>(c.tp[k]);
    const double p = c.tp[k] + c.fp[k] ? tp / (c.tp[k] + c.fp[k]) : 0.0;
    const double r = c.tp[k] + c.fn[k] ? tp / (c.tp[k] + c.fn[k]) : 0.0;
    m.precision[k] = p;
    m.recall[k] = r;
    m.f[k] = 2 * p * r / (p + r + 1e-6);
    m.mean_precision += p / kEaThresholds;
    m.mean_recall += r / kEaThresholds;
    m.mean_f += m.f[k] / kEaThresholds;
  }
  m.f_at_95 = m.f[94];
  return m;
}

}  // namespace agronav

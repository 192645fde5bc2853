#include "agronav/row_lattice.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

// A candidate as the lattice sees it: where it crosses the bottom row.
struct Crossing {
  double u = 0;
  double weight = 0;
};

struct Phase {
  double spacing = 0, phase = 0, score = 0;
};

// The distance of u to the nearest row of the lattice (spacing, phase) and that row's index.
std::pair<double, long> NearestRow(double u, double spacing, double phase) {
  const long k = std::lround((u - phase) / spacing);
  return {std::abs(u - (phase + k * spacing)), k};
}

// The lattice's score: the candidates' score it explains (a triangular
// kernel of the distance to the nearest row, in shares of the tolerance)
// less `empty_cost` for each row between its outermost seen rows that no
// candidate lies on: a narrower lattice explains as much but invents rows.
double LatticeScore(const std::vector<Crossing>& crossings, double spacing, double phase, double tolerance,
                    double empty_cost) {
  double score = 0;
  std::set<long> seen;
  for (const Crossing& c : crossings) {
    const auto [distance, k] = NearestRow(c.u, spacing, phase);
    if (distance >= tolerance * spacing) continue;
    score += c.weight * (1.0 - distance / (tolerance * spacing));
    seen.insert(k);
  }
  if (seen.empty()) return 0;
  const long rows = *seen.rbegin() - *seen.begin() + 1;
  return score - empty_cost * static_cast<double>(rows - static_cast<long>(seen.size()));
}

// The best phase of one spacing: every candidate's own position is tried
// (the best lattice under the triangular kernel passes through one of them).
Phase BestPhase(const std::vector<Crossing>& crossings, double spacing, double tolerance, double empty_cost) {
  Phase best{spacing, 0, -1e300};
  for (const Crossing& c : crossings) {
    const double score = LatticeScore(crossings, spacing, c.u, tolerance, empty_cost);
    if (score > best.score) best = {spacing, c.u, score};
  }
  return best;
}

// Weighted least squares of u = phase + k spacing over the candidates on the
// lattice; the lattice unchanged where they are on fewer than two rows.
Phase Refine(const std::vector<Crossing>& crossings, Phase p, double tolerance, double empty_cost) {
  double sw = 0, sk = 0, su = 0, skk = 0, sku = 0;
  for (const Crossing& c : crossings) {
    const auto [distance, k] = NearestRow(c.u, p.spacing, p.phase);
    if (distance >= tolerance * p.spacing) continue;
    sw += c.weight, sk += c.weight * k, su += c.weight * c.u, skk += c.weight * k * k, sku += c.weight * k * c.u;
  }
  const double det = sw * skk - sk * sk;
  if (sw <= 0 || det <= 1e-9 * sw * sw) return p;
  Phase refined = p;
  refined.spacing = (sw * sku - sk * su) / det;
  refined.phase = (su - refined.spacing * sk) / sw;
  if (!(refined.spacing > 0)) return p;
  refined.score = LatticeScore(crossings, refined.spacing, refined.phase, tolerance, empty_cost);
  return refined.score >= p.score ? refined : p;
}

// The weighted mean direction of lines (angles doubled: a line has no sense).
Point MeanDirection(const std::vector<ScoredLine>& lines) {
  double c = 0, s = 0;
  for (const ScoredLine& l : lines) {
    const double a = std::atan2(l.line.p2.y - l.line.p1.y, l.line.p2.x - l.line.p1.x);
    c += l.score * std::cos(2 * a), s += l.score * std::sin(2 * a);
  }
  const double a = 0.5 * std::atan2(s, c);
  return {std::cos(a), std::sin(a)};
}

}  // namespace

void RowLatticeOptions::Validate() const {
  vanishing_point.Validate();
  if (!(min_spacing_fraction > 0 && min_spacing_fraction < max_spacing_fraction))
    throw ConfigError(fmt::format("row_lattice.min_spacing_fraction = {}: must be in (0, max_spacing_fraction = {})",
                                  min_spacing_fraction, max_spacing_fraction));
  if (!(max_spacing_fraction <= 4))
    throw ConfigError(fmt::format("row_lattice.max_spacing_fraction = {}: must be at most 4", max_spacing_fraction));
  if (!(tolerance > 0 && tolerance < 0.5))
    throw ConfigError(fmt::format("row_lattice.tolerance = {}: must be in (0, 0.5)", tolerance));
  if (!(empty_row_cost >= 0))
    throw ConfigError(fmt::format("row_lattice.empty_row_cost = {}: must be >= 0", empty_row_cost));
}

int RowLattice::seen() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const LatticeRow& r) { return r.seen(); }));
}

RowLattice FitRowLattice(const std::vector<ScoredLine>& candidates, ImageSize size, const RowLatticeOptions& options) {
  RowLattice lattice;
  const VanishingPointFit fit = FitVanishingPoint(candidates, size, options.vanishing_point);
  if (!fit.point && !fit.parallel) {
    lattice.reason = "the rows share no vanishing point";
    return lattice;
  }
  const double bottom = size.height - 1;
  std::vector<Crossing> crossings;
  for (const ScoredLine& l : fit.lines)
    if (const auto u = XAtRow(l.line, bottom); u && l.score > 0) crossings.push_back({*u, l.score});
  double total = 0;
  for (const ScoredLine& l : candidates) total += std::max(0.0, l.score);
  if (crossings.size() < 2 || total <= 0) {
    lattice.reason = "fewer than two rows on the vanishing point";
    return lattice;
  }

  const double tolerance = options.tolerance;
  const auto [lowest, highest] = std::minmax_element(crossings.begin(), crossings.end(),
                                                     [](const Crossing& a, const Crossing& b) { return a.u < b.u; });
  const double spread = highest->u - lowest->u;
  const double smallest = options.min_spacing_fraction * size.width;
  const double largest = std::min(options.max_spacing_fraction * size.width, spread * (1 + tolerance));
  if (largest < smallest) {
    lattice.reason = "the rows lie closer together than the smallest spacing";
    return lattice;
  }
  double weight = 0;
  for (const Crossing& c : crossings) weight += c.weight;
  const double empty_cost = options.empty_row_cost * weight / static_cast<double>(crossings.size());
  // The best score, the widest spacing among equals (spacings ascend).
  Phase chosen{0, 0, -1e300};
  for (double s = smallest; s <= largest; s *= 1.01)
    if (const Phase p = BestPhase(crossings, s, tolerance, empty_cost); p.score >= chosen.score) chosen = p;
  chosen = Refine(crossings, chosen, tolerance, empty_cost);

  // Rows from the leftmost to the rightmost candidate on the lattice.
  std::map<long, std::pair<double, double>> seen;  // row -> (summed weight, weighted sum of u)
  double explained = 0;
  for (const Crossing& c : crossings) {
    const auto [distance, k] = NearestRow(c.u, chosen.spacing, chosen.phase);
    if (distance >= tolerance * chosen.spacing) continue;
    seen[k].first += c.weight;
    seen[k].second += c.weight * c.u;
    explained += c.weight;
  }
  if (seen.size() < 2) {
    lattice.reason = "no spacing places two rows";
    return lattice;
  }
  const Point direction = fit.point ? Point{} : MeanDirection(fit.lines);
  for (long k = seen.begin()->first; k <= seen.rbegin()->first; ++k) {
    const auto it = seen.find(k);
    const double support = it == seen.end() ? 0 : it->second.first;
    const double u = it == seen.end() ? chosen.phase + k * chosen.spacing : it->second.second / support;
    const Point low{u, bottom};
    const Point far = fit.point ? *fit.point : Point{u + direction.x, bottom + direction.y};
    if (const auto line = ClipToImage({far, low}, size)) lattice.rows.push_back({*line, support});
  }
  lattice.found = lattice.seen() >= 2;
  if (!lattice.found) lattice.reason = "fewer than two seen rows in view";
  lattice.vanishing_point = fit.point;
  lattice.spacing = chosen.spacing;
  lattice.explained_share = explained / total;
  return lattice;
}

}  // namespace agronav

#include "agronav/row_lattice.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "agronav/error.hpp"

namespace agronav {
namespace {

// A candidate as the lattice sees it: where it crosses the bottom row, and
// how far a turn of the detector's angular precision about the middle of
// its part below the vanishing point moves that crossing (the further a row
// leans from the vertical, the more).
struct Crossing {
  double u = 0;
  double weight = 0;
  double slack = 0;
};

struct Phase {
  double spacing = 0, phase = 0, score = 0;
};

struct OnRow {
  long k = 0;              // the lattice row
  double closeness = 0;    // 1 on the row, falling to 0 at the tolerance
};

// Can the lattice tell which of its rows the candidate is on? Not where its
// slack reaches half the spacing: it is then neither for nor against one.
bool Placeable(const Crossing& c, double spacing, double tolerance) {
  return std::max(tolerance * spacing, c.slack) < 0.5 * spacing;
}

std::optional<OnRow> RowOf(const Crossing& c, double spacing, double phase, double tolerance) {
  if (!Placeable(c, spacing, tolerance)) return std::nullopt;
  const double allowed = std::max(tolerance * spacing, c.slack);
  const long k = std::lround((c.u - phase) / spacing);
  const double distance = std::abs(c.u - (phase + k * spacing));
  if (distance >= allowed) return std::nullopt;
  return OnRow{k, 1.0 - distance / allowed};
}

// The lattice's score: the candidates' score it explains (weighed by their
// closeness to a row) less `empty_cost` for each row between its outermost
// seen rows that no candidate lies on: a narrower lattice explains as much
// but invents rows.
double LatticeScore(const std::vector<Crossing>& crossings, double spacing, double phase, double tolerance,
                    double empty_cost) {
  double score = 0;
  std::set<long> seen;
  for (const Crossing& c : crossings)
    if (const auto on = RowOf(c, spacing, phase, tolerance)) {
      score += c.weight * on->closeness;
      seen.insert(on->k);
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
    const auto on = RowOf(c, p.spacing, p.phase, tolerance);
    if (!on) continue;
    const double w = c.weight, k = static_cast<double>(on->k);
    sw += w, sk += w * k, su += w * c.u, skk += w * k * k, sku += w * k * c.u;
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
  if (!(angle_precision_deg >= 0 && angle_precision_deg < 10))
    throw ConfigError(fmt::format("row_lattice.angle_precision_deg = {}: must be in [0, 10)", angle_precision_deg));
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
  // Half the height of the rows' part of the image: where a detector's turn is centred.
  const double lever = 0.5 * (bottom - (fit.point ? std::max(0.0, fit.point->y) : 0.0));
  const double precision = options.angle_precision_deg * M_PI / 180;
  auto slack = [&](double lean) { return lever * precision * (1 + lean * lean); };  // lean: tan from the vertical
  std::vector<Crossing> crossings;
  for (const ScoredLine& l : fit.lines) {
    const auto u = XAtRow(l.line, bottom);
    const auto u_above = XAtRow(l.line, bottom - 1);
    if (!u || !u_above || !(l.score > 0)) continue;
    crossings.push_back({*u, l.score, slack(*u - *u_above)});
  }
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
  double explained = 0, unplaceable = 0;
  for (const Crossing& c : crossings) {
    if (!Placeable(c, chosen.spacing, tolerance)) {
      unplaceable += c.weight;
      continue;
    }
    const auto on = RowOf(c, chosen.spacing, chosen.phase, tolerance);
    if (!on) continue;
    seen[on->k].first += c.weight;
    seen[on->k].second += c.weight * c.u;
    explained += c.weight;
  }
  if (seen.size() < 2) {
    lattice.reason = "no spacing places two rows";
    return lattice;
  }
  const Point direction = fit.point ? Point{} : MeanDirection(fit.lines);
  auto row_line = [&](double u) {
    const Point far = fit.point ? *fit.point : Point{u + direction.x, bottom + direction.y};
    return ClipToImage({far, {u, bottom}}, size);
  };
  for (long k = seen.begin()->first; k <= seen.rbegin()->first; ++k) {
    const auto it = seen.find(k);
    const double support = it == seen.end() ? 0 : it->second.first;
    const double u = it == seen.end() ? chosen.phase + k * chosen.spacing : it->second.second / support;
    if (const auto line = row_line(u)) lattice.rows.push_back({*line, support});
  }
  // Beyond: outwards while the row is in view and a candidate there could be placed.
  constexpr int kMostBeyond = 32;
  for (const long step : {-1L, 1L}) {
    std::vector<Line> side;
    for (long k = (step < 0 ? seen.begin()->first : seen.rbegin()->first) + step;
         static_cast<int>(side.size()) < kMostBeyond; k += step) {
      const double u = chosen.phase + k * chosen.spacing;
      const double lean = fit.point ? (u - fit.point->x) / (bottom - fit.point->y)
                                    : (std::abs(direction.y) > 1e-9 ? direction.x / direction.y : 1e9);
      if (!Placeable({u, 0, slack(lean)}, chosen.spacing, tolerance)) break;
      const auto line = row_line(u);
      if (!line) break;
      side.push_back(*line);
    }
    if (step < 0) std::reverse(side.begin(), side.end());
    lattice.beyond.insert(step < 0 ? lattice.beyond.begin() : lattice.beyond.end(), side.begin(), side.end());
  }
  lattice.found = lattice.seen() >= 2;
  if (!lattice.found) lattice.reason = "fewer than two seen rows in view";
  lattice.vanishing_point = fit.point;
  lattice.spacing = chosen.spacing;
  lattice.explained_share = total > unplaceable ? explained / (total - unplaceable) : 0;
  return lattice;
}

}  // namespace agronav

// The rows of one field are parallel and evenly spaced on the ground: in the
// image they meet at one vanishing point (or are parallel, seen from above)
// and cross a line of constant depth at evenly spaced points. Given
// candidate rows (a teacher's lines with their scores), the lattice that
// explains most of their score: its point, its spacing and phase along the
// image's bottom row, and the rows it places from the leftmost to the
// rightmost candidate it explains, each either seen (a candidate lies on it)
// or filled (a gap between seen rows: a field is sown at one spacing).
// Self-training reads it to trust a teacher's rows and to complete them
// (tools/pseudo_label.hpp). No torch here.
//
// The bottom row is taken as a line of constant depth, which holds for a
// camera without roll; a few degrees of roll move the far rows' crossings
// by less than the tolerance.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "agronav/geometry.hpp"
#include "agronav/vanishing_point.hpp"

namespace agronav {

struct RowLatticeOptions {
  VanishingPointOptions vanishing_point;  // the candidates' common point
  // The spacing searched, as a share of the image width along its bottom row.
  double min_spacing_fraction = 0.04;
  double max_spacing_fraction = 1.0;
  // A candidate lies on a lattice row when its crossing of the bottom row is
  // within this share of the spacing.
  double tolerance = 0.15;
  // ... or, for a row leaning far from the vertical, within the distance a
  // turn of this many degrees moves its crossing: a detector places a line's
  // angle to about a degree, and there that moves the crossing of a row near
  // the horizon by more than the spacing. Where that reaches half the
  // spacing the lattice cannot tell which row a candidate is on: it counts
  // neither for the lattice nor against it.
  double angle_precision_deg = 1.0;
  // A lattice scores the candidates' score it explains less this share of
  // the mean candidate's score for each row between its outermost seen rows
  // that no candidate lies on: half the true spacing (or any fraction)
  // explains the same candidates, with every other row empty.
  double empty_row_cost = 0.5;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

struct LatticeRow {
  Line line;             // border to border, through the lattice's point
  double support = 0;    // the summed score of the candidates on it (0: filled)
  bool seen() const { return support > 0; }
};

struct RowLattice {
  bool found = false;
  std::string reason;  // why no lattice, when !found
  std::optional<Point> vanishing_point;  // finite point; nothing when the rows are parallel
  double spacing = 0;  // between neighbouring rows' crossings of the bottom row, in pixels
  std::vector<LatticeRow> rows;  // left to right at the bottom row
  // The lattice's rows beyond its outermost seen ones, in view, out to
  // where it can still place a row: no look confirmed them, and none may be
  // there (a field's edge, a headland), so a learner should take them as
  // neither row nor not-row. Left to right.
  std::vector<Line> beyond;
  // The share of the candidates' score on the lattice's rows (of those it
  // can place): 1 when every candidate is explained; low when strong lines
  // disagree with it.
  double explained_share = 0;
  int seen() const;
  int filled() const { return static_cast<int>(rows.size()) - seen(); }
};

// The lattice of the candidates in an image of `size`. No lattice (found =
// false, with a reason) for fewer than two candidates on one point, or no
// spacing that places two of them.
RowLattice FitRowLattice(const std::vector<ScoredLine>& candidates, ImageSize size, const RowLatticeOptions& options);

}  // namespace agronav

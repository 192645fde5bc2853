// Rows and classes from a fused teacher (pseudo_label.hpp).
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/classical.hpp"
#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/image_io.hpp"
#include "agronav/overlay.hpp"
#include "agronav/horizon.hpp"
#include "agronav/progress.hpp"
#include "agronav/structure_rows.hpp"
#include "agronav/tools/contact_sheet.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/pseudo_label.hpp"

namespace agronav {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

constexpr int kContactSheetEach = 12;

json RecordJson(const std::string& source, long long frame, const RowPseudoLabel& p) {
  json lines = json::array();
  for (const ScoredLine& l : p.rows)
    lines.push_back({{"x1", l.line.p1.x}, {"y1", l.line.p1.y}, {"x2", l.line.p2.x}, {"y2", l.line.p2.y},
                     {"score", l.score}});
  json record = {{"source", source}, {"frame", frame}, {"status", p.kept ? "ok" : "no_lane"},
                 {"reason", p.reason}, {"lines", lines}, {"steering", nullptr}};
  if (p.kept) record["looks"] = p.looks;
  if (p.lattice.found) {
    record["rows_seen"] = p.lattice.seen();
    record["rows_filled"] = p.lattice.filled();
    record["explained_share"] = p.lattice.explained_share;
  }
  return record;
}

// A look's lines weighed by its own best (network probabilities and
// classical contrasts are on other scales): its strongest line counts 1.
std::vector<ScoredLine> Normalized(std::vector<ScoredLine> lines) {
  double best = 0;
  for (const ScoredLine& l : lines) best = std::max(best, l.score);
  for (ScoredLine& l : lines) {
    l.score = best > 0 ? l.score / best : 0;
    l.points.clear();  // the lattice is of straight rows
  }
  return lines;
}

// The frame with its labels, seen rows green and filled rows yellow.
cv::Mat Picture(const cv::Mat& bgr, const RowPseudoLabel& p) {
  cv::Mat picture = p.labels.empty() ? bgr.clone() : OverlayLabels(bgr, p.labels, ClassSet::kAdaptation);
  const int thickness = std::max(2, bgr.cols / 320);
  for (const LatticeRow& r : p.lattice.rows)
    cv::line(picture, cv::Point2d(r.line.p1.x, r.line.p1.y), cv::Point2d(r.line.p2.x, r.line.p2.y),
             r.seen() ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 255, 255), thickness, cv::LINE_AA);
  return picture;
}

}  // namespace

void RowPseudoLabelOptions::Validate() const {
  if (!(candidate_threshold > 0 && candidate_threshold < 1))
    throw ConfigError(fmt::format("candidate_threshold = {}: must be in (0, 1)", candidate_threshold));
  lattice.Validate();
  if (min_seen_rows < 2) throw ConfigError(fmt::format("min_seen_rows = {}: must be >= 2", min_seen_rows));
  if (!(min_explained_share >= 0 && min_explained_share <= 1))
    throw ConfigError(fmt::format("min_explained_share = {}: must be in [0, 1]", min_explained_share));
  if (every < 1) throw ConfigError(fmt::format("every = {}: must be >= 1", every));
}

RowPseudoLabel TrustRows(const std::vector<ScoredLine>& candidates, ImageSize size,
                         const RowPseudoLabelOptions& options) {
  RowPseudoLabel p;
  p.lattice = FitRowLattice(candidates, size, options.lattice);
  if (!p.lattice.found) {
    p.reason = p.lattice.reason;
  } else if (p.lattice.seen() < options.min_seen_rows) {
    p.reason = fmt::format("{} rows seen (fewer than {})", p.lattice.seen(), options.min_seen_rows);
  } else if (p.lattice.explained_share < options.min_explained_share) {
    p.reason = fmt::format("the lattice explains {:.2f} of the candidates (less than {:.2f})",
                           p.lattice.explained_share, options.min_explained_share);
  } else {
    p.kept = true;
    for (const LatticeRow& r : p.lattice.rows) p.rows.push_back({r.line, r.support, {}});
  }
  return p;
}

RowPseudoLabel TrustLooks(const std::vector<RowLook>& looks, ImageSize size, const RowPseudoLabelOptions& options) {
  std::vector<RowPseudoLabel> trusted;
  std::vector<std::string> names, refusals;
  std::vector<ScoredLine> merged;
  for (const RowLook& look : looks) {
    const std::vector<ScoredLine> lines = Normalized(look.lines);
    RowPseudoLabel p = TrustRows(lines, size, options);
    if (!p.kept) {
      refusals.push_back(look.name + ": " + (lines.empty() ? std::string("no rows") : p.reason));
      continue;
    }
    p.looks = {look.name};
    trusted.push_back(std::move(p));
    names.push_back(look.name);
    merged.insert(merged.end(), lines.begin(), lines.end());
  }
  if (trusted.empty()) {
    RowPseudoLabel p;
    p.reason = fmt::format("{}", fmt::join(refusals, "; "));
    return p;
  }
  if (trusted.size() > 1) {
    RowPseudoLabel together = TrustRows(merged, size, options);
    if (together.kept) {
      together.looks = names;
      return together;
    }
  }
  // One look, or looks whose lattices differ: the one that sees the most rows.
  return *std::max_element(trusted.begin(), trusted.end(), [](const RowPseudoLabel& a, const RowPseudoLabel& b) {
    return a.lattice.seen() < b.lattice.seen();
  });
}

RowPseudoLabel PseudoLabelFrame(const FusedModel& teacher, const cv::Mat& frame_bgr,
                                const RowPseudoLabelOptions& options) {
  const ImageSize size{frame_bgr.cols, frame_bgr.rows};
  const FusedAnalysis look = teacher.Analyse(frame_bgr);
  std::vector<ScoredLine> network = teacher.Lines(look, "row", options.candidate_threshold);
  cv::Mat labels = look.labels.clone();
  if (options.mirror) {
    cv::Mat mirrored;
    cv::flip(frame_bgr, mirrored, 1);
    const FusedAnalysis second = teacher.Analyse(mirrored);
    for (ScoredLine l : teacher.Lines(second, "row", options.candidate_threshold)) {
      l.line = FlipHorizontally(l.line, size.width);
      network.push_back(std::move(l));
    }
    cv::Mat back;
    cv::flip(second.labels, back, 1);
    labels.setTo(kIgnoreLabel, labels != back);
  }
  // Lines at or above the horizon (the field's edge, a tree line) are never rows.
  const std::optional<Line> horizon = EstimateHorizon(look.labels, {});
  std::vector<RowLook> looks = {{"network", KeepLinesBelowHorizon(network, horizon, size, {})}};
  if (options.vegetation_rows)
    looks.push_back({"vegetation", KeepLinesBelowHorizon(DetectCropRows(look.labels == adaptation::kVegetation, {}),
                                                         horizon, size, {})});
  if (options.structure_rows && horizon) looks.push_back({"structure", DetectStructureRows(frame_bgr, *horizon, {})});
  RowPseudoLabel p = TrustLooks(looks, size, options);
  p.labels = labels;
  return p;
}

RowPseudoLabelReport PseudoLabelRows(const FusedModel& teacher, const std::string& input,
                                     const RowPseudoLabelOptions& options) {
  options.Validate();
  const auto source = OpenFrameSource(input);  // a missing or unreadable input: InputError naming it
  RowPseudoLabelReport report = PseudoLabelRows(teacher, *source, options);
  if (report.frames == 0) throw InputError(input + ": no frame could be read");
  return report;
}

RowPseudoLabelReport PseudoLabelRows(const FusedModel& teacher, FrameSource& source,
                                     const RowPseudoLabelOptions& options) {
  options.Validate();
  const fs::path out(options.output_dir);
  for (const char* sub : {"images", "rows", "unsure", "labels", "splits"})
    EnsureWritableDirectory((out / sub).string());

  RowPseudoLabelReport report;
  std::string records, split;
  std::vector<cv::Mat> sheet;
  std::vector<std::string> captions;
  int shown_kept = 0, shown_rejected = 0;
  const auto bar = MakeProgressBar(options.show_progress, "pseudo-label rows", source.Total());
  FrameItem item;
  long long looked_at = 0;
  while (source.Next(item)) {
    if (bar) bar->Update(++looked_at);
    if (!item.error.empty() || item.index % options.every != 0) continue;  // a bad file is the reader's to report
    const std::string id =
        source.IsStream() ? fmt::format("{:06}", item.index) : fs::path(item.source).stem().string();
    const RowPseudoLabel p = PseudoLabelFrame(teacher, item.bgr, options);
    ++report.frames;
    records += RecordJson(item.source, item.index, p).dump() + "\n";
    if (p.kept) {
      WriteImageAtomic((out / "images" / (id + ".jpg")).string(), item.bgr);
      std::vector<Line> rows;
      for (const ScoredLine& l : p.rows) rows.push_back(l.line);
      WriteTextAtomic((out / "rows" / (id + ".txt")).string(), NklLinesText(rows));
      WriteTextAtomic((out / "unsure" / (id + ".txt")).string(), NklLinesText(p.lattice.beyond));
      WriteImageAtomic((out / "labels" / (id + ".png")).string(), p.labels);
      split += id + "\n";
      ++report.kept;
      report.rows_seen += p.lattice.seen();
      report.rows_filled += p.lattice.filled();
    }
    int& shown = p.kept ? shown_kept : shown_rejected;
    if (shown++ < kContactSheetEach) {
      sheet.push_back(Picture(item.bgr, p));
      captions.push_back(p.kept ? fmt::format("KEPT {}: {} seen, {} filled", id, p.lattice.seen(), p.lattice.filled())
                                : fmt::format("rejected {}: {}", id, p.reason));
    }
  }
  if (bar) bar->Finish();
  report.records = (out / "records.jsonl").string();
  report.contact_sheet = (out / "contact_sheet.jpg").string();
  WriteTextAtomic(report.records, records);
  WriteTextAtomic((out / "splits" / "train.txt").string(), split);
  WriteImageAtomic(report.contact_sheet, ContactSheet(sheet, captions, 4, 320));
  return report;
}

}  // namespace agronav

#include "tools/adapt/adapt_report.hpp"

#include <ctime>
#include <filesystem>
#include <functional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "agronav/frame_source.hpp"
#include "agronav/html_report.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr int kPictures = 6;

std::string Utc() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return text;
}

// The measures' table: a column for the base, one for each candidate judged.
std::vector<std::string> MeasureHeader(const AdaptReport& r) {
  std::vector<std::string> header = {"measure", "base"};
  for (const AdaptCandidate& c : r.candidates)
    header.push_back(c.share == 1 ? std::string("adapted") : fmt::format("blended {:.2f}", c.share));
  if (r.candidates.empty()) header.push_back("adapted");
  return header;
}

std::vector<std::vector<std::string>> MeasureRows(const std::vector<std::string>& guard_names, const AdaptReport& r) {
  const auto row = [&](const std::string& measure, const std::function<std::string(const AdaptMeasures&)>& cell) {
    std::vector<std::string> cells = {measure, cell(r.base)};
    for (const AdaptCandidate& c : r.candidates) cells.push_back(cell(c.measures));
    if (r.candidates.empty()) cells.push_back("(not trained)");
    return cells;
  };
  std::vector<std::vector<std::string>> rows = {
      row("check frames with a lane", [](const AdaptMeasures& m) { return fmt::format("{} of {}", m.lane_frames, m.frames); }),
      row("check frames in stop", [](const AdaptMeasures& m) { return std::to_string(m.stop_frames); }),
      row("tracked heading change, p95 (deg)",
          [](const AdaptMeasures& m) { return fmt::format("{:.2f}", m.heading_change_p95_deg); }),
      row("lane against its mirror image's: offset median (W) / heading median (deg), frames",
          [](const AdaptMeasures& m) {
            return fmt::format("{:.4f} / {:.2f}, {}", m.mirror_offset_p50, m.mirror_heading_p50_deg, m.mirror_frames);
          })};
  for (size_t i = 0; i < guard_names.size(); ++i)
    rows.push_back(row(guard_names[i], [i](const AdaptMeasures& m) { return fmt::format("{:.4f}", m.guard_scores.at(i)); }));
  return rows;
}

// Up to kPictures frames, evenly spread, of a check run's annotated video or folder.
std::vector<cv::Mat> Pictures(const std::string& annotated) {
  std::vector<cv::Mat> pictures;
  if (annotated.empty() || !fs::exists(annotated)) return pictures;
  auto source = OpenFrameSource(annotated);
  const long long total = source->Total();
  if (total <= 0) return pictures;
  FrameItem item;
  long long next = 0;
  while (static_cast<int>(pictures.size()) < kPictures && source->Next(item)) {
    if (item.index < (next * total) / kPictures + total / (2 * kPictures)) continue;
    if (item.error.empty()) pictures.push_back(item.bgr.clone());
    ++next;
  }
  return pictures;
}

cv::Mat SideBySide(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat right;
  cv::resize(b, right, cv::Size(std::max(1, b.cols * a.rows / std::max(1, b.rows)), a.rows));
  cv::Mat both;
  cv::hconcat(a, right, both);
  return both;
}

}  // namespace

std::string CandidateName(double share) { return share == 1 ? std::string("adapted") : fmt::format("blend-{:.2f}", share); }

void WriteAdaptCard(const AdaptOptions& o, const std::vector<std::string>& guard_names, const AdaptReport& r,
                    const std::string& path) {
  std::string card = fmt::format("# Adapted model: {}\n\n", r.decision.keep_adapted ? "kept" : "not kept (the base stays)");
  card += fmt::format("- Decision: {}.\n", r.decision.reason);
  card += fmt::format("- Base model: `{}`\n- Input: `{}`, {} frames: the first {} adapt, the last {} check\n", o.base_model,
                      o.input, r.frames, r.adapt_frames, r.check_frames);
  card += fmt::format("- Pseudo-label rule: rows at Hough probability >= {}, at least {} on one lattice explaining "
                      ">= {} of the candidates' score, every {} frame(s); at least {} trusted frames to train a round\n",
                      o.pseudo.candidate_threshold, o.pseudo.min_seen_rows, o.pseudo.min_explained_share,
                      o.pseudo.every, o.min_trusted_frames);
  std::vector<std::string> replay;
  for (const FusedTrainSource& s : o.training.sources) replay.push_back(fmt::format("{} ({})", s.dataset, s.weight));
  card += fmt::format("- Stage: {} rounds at most in {} min, the pseudo-labelled frames weighed {} against the "
                      "replay: {}\n",
                      o.rounds, o.minutes, o.pseudo_weight, fmt::join(replay, ", "));
  for (size_t i = 0; i < r.rounds.size(); ++i) {
    const AdaptRound& round = r.rounds[i];
    card += fmt::format("- Round {}: {} of {} adaptation frames trusted ({} rows seen, {} filled between them)", i + 1,
                        round.pseudo.kept, round.pseudo.frames, round.pseudo.rows_seen, round.pseudo.rows_filled);
    card += round.trained ? fmt::format("; {} iterations in {:.1f} min\n", round.iterations, round.train_seconds / 60)
                          : std::string("; too few to train on\n");
  }
  card += fmt::format("- Rule: kept when no fewer check frames have a lane, no more stop, the tracked heading change "
                      "p95 and the lane's disagreement with its mirror image's (offset and heading medians) are at "
                      "most 1.1 x the base's (+ 0.1 deg, + 0.002 W), one of them is better (more lanes, fewer stops, "
                      "one of the others 10% lower), and every guard set loses at most {}; judged for the adapted weights' "
                      "shares {} of a blend with the base's, in turn, the first kept.\n- Date: {}\n\n",
                      o.max_loss, fmt::join(o.blend_shares, ", "), Utc());
  const std::vector<std::string> header = MeasureHeader(r);
  card += fmt::format("| {} |\n|", fmt::join(header, " | "));
  for (size_t i = 0; i < header.size(); ++i) card += "---|";
  card += "\n";
  for (const auto& row : MeasureRows(guard_names, r)) card += fmt::format("| {} |\n", fmt::join(row, " | "));
  WriteTextAtomic(path, card);
}

void WriteAdaptPage(const AdaptOptions& o, const std::vector<std::string>& guard_names, const AdaptReport& r,
                    const std::string& annotated_base, const std::string& annotated_adapted, const std::string& path) {
  HtmlReport page("agronav adapt: " + o.input);
  page.AddSummary({{"decision", (r.decision.keep_adapted ? "adapted model kept: " : "base kept: ") + r.decision.reason},
                   {"base model", o.base_model},
                   {"frames", fmt::format("{}: {} adapt, {} check", r.frames, r.adapt_frames, r.check_frames)},
                   {"rounds", [&] {
                      std::vector<std::string> rounds;
                      for (const AdaptRound& round : r.rounds)
                        rounds.push_back(fmt::format("{} of {} frames trusted, {}", round.pseudo.kept,
                                                     round.pseudo.frames,
                                                     round.trained ? fmt::format("{} iterations in {:.1f} min",
                                                                                 round.iterations,
                                                                                 round.train_seconds / 60)
                                                                   : std::string("not trained")));
                      return fmt::format("{}", fmt::join(rounds, "; "));
                    }()}});
  page.AddSection("Before and after, on the check frames and the guard sets");
  page.AddTable(MeasureHeader(r), MeasureRows(guard_names, r));
  page.AddLink("the base's check run", "check/base/report.html");
  for (const AdaptCandidate& c : r.candidates)
    page.AddLink(fmt::format("the {} model's check run", CandidateName(c.share)),
                 fmt::format("check/{}/report.html", CandidateName(c.share)));
  for (size_t i = 0; i < r.rounds.size(); ++i)
    page.AddLink(fmt::format("round {}'s pseudo-labels (kept and refused frames)", i + 1),
                 fmt::format("round-{}/pseudo/contact_sheet.jpg", i + 1));
  const std::vector<cv::Mat> base = Pictures(annotated_base), adapted = Pictures(annotated_adapted);
  page.AddSection(r.trained() ? "Check frames: base (left), adapted (right)" : "Check frames: base");
  for (size_t i = 0; i < base.size(); ++i)
    page.AddPicture(i < adapted.size() ? SideBySide(base[i], adapted[i]) : base[i], fmt::format("check frame {}", i + 1),
                    1280);
  page.Write(path);
}

}  // namespace agronav

#include <cstdio>

#include "agronav/error.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/pseudo_label.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct PseudoFlags {
  std::string model;
  std::string images;
  PseudoLabelOptions options;
  std::vector<std::string> class_thresholds;  // NAME=VALUE
  bool rows = false;  // a fused teacher: rows and classes
  RowPseudoLabelOptions row_options;
  int input_width = 640;
  std::string precision;
  int threads = 0;
};

// "vegetation=0.6" -> options.class_thresholds["vegetation"] = 0.6. Only the
// form is checked here; the range is PseudoLabelOptions::Validate's.
void ParseClassThresholds(const std::vector<std::string>& pairs, PseudoLabelOptions& options) {
  for (const std::string& pair : pairs) {
    const size_t eq = pair.find('=');
    size_t used = 0;
    double value = 0;
    try {
      if (eq != std::string::npos) value = std::stod(pair.substr(eq + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (eq == std::string::npos || eq == 0 || used == 0 || eq + 1 + used != pair.size())
      throw ConfigError("--class-threshold " + pair + ": expected CLASS=VALUE, e.g. vegetation=0.6");
    options.class_thresholds[pair.substr(0, eq)] = value;
  }
}

// A fused teacher: its rows made one lattice, its classes where two looks agree.
int RunRows(PseudoFlags& flags) {
  flags.row_options.output_dir = flags.options.output_dir;
  flags.row_options.Validate();  // before the teacher loads
  FusedModelOptions fused;
  if (!flags.precision.empty()) fused.precision = RunnablePrecision(ParsePrecision(flags.precision));
  const auto teacher = FusedModel::Load(flags.model, fused);
  const RowPseudoLabelReport r = PseudoLabelRows(*teacher, flags.images, flags.row_options);
  std::printf("%d frames labelled by %s, %d trusted (%d rows seen, %d filled between them)\n", r.frames,
              flags.model.c_str(), r.kept, r.rows_seen, r.rows_filled);
  std::printf("  records: %s\n  contact sheet: %s\n", r.records.c_str(), r.contact_sheet.c_str());
  std::printf("  train on them with a stage source pseudo-rows:%s:train\n", flags.row_options.output_dir.c_str());
  return 0;
}

int Run(PseudoFlags flags) {
  ConfigureThreads(flags.threads);
  if (flags.rows) return RunRows(flags);
  ParseClassThresholds(flags.class_thresholds, flags.options);
  flags.options.Validate();  // before the teacher loads
  SegmenterOptions seg;
  seg.input_width = flags.input_width;
  if (!flags.precision.empty()) seg.precision = RunnablePrecision(ParsePrecision(flags.precision));
  const auto teacher = LearnedSegmenter::Load(flags.model, seg);
  const PseudoLabelReport r = PseudoLabel(*teacher, flags.images, flags.options);
  std::printf("%zu images labelled by %s, %d kept (%s)\n", r.scores.size(), flags.model.c_str(), r.kept,
              flags.options.keep_top_fraction > 0 ? "top fraction" : "confident share");
  std::printf("  labels: %s/labels (kept: splits/train.txt)\n  report: %s\n  contact sheet: %s\n",
              flags.options.output_dir.c_str(), r.csv.c_str(), r.contact_sheet.c_str());
  std::printf("  train on them with a stage source agroscapes:%s:train\n", flags.options.output_dir.c_str());
  return 0;
}

}  // namespace

void AddPseudoLabelCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<PseudoFlags>();
  CLI::App* c = app.add_subcommand("pseudo-label", "Label unlabelled frames with a teacher model, keeping confident ones");
  c->add_option("--model", flags->model, "Teacher model file (agronav train seg; with --rows agronav train fused)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--images", flags->images, "Directory of unlabelled images (with --rows also a video)")
      ->required()
      ->check(CLI::ExistingPath);
  c->add_option("--out", flags->options.output_dir, "Output directory (Agroscapes layout)")->capture_default_str();
  c->add_option("--threshold", flags->options.confidence_threshold, "Pixels whose softmax maximum is below become ignore")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--class-threshold", flags->class_thresholds,
                "CLASS=VALUE: another threshold for pixels the teacher gives CLASS (repeatable), e.g. vegetation=0.6");
  c->add_option("--min-share", flags->options.min_confident_share, "Keep images with at least this share of confident pixels")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--top-fraction", flags->options.keep_top_fraction,
                "Instead keep this fraction of images with the highest mean confidence")
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("--rows", flags->rows,
             "The teacher is a fused model: its crop rows (one lattice over the frame and its mirror image, "
             "gaps between seen rows filled) and its classes where both looks agree; writes the pseudo-rows layout");
  c->add_option("--candidate-threshold", flags->row_options.candidate_threshold,
                "--rows: Hough probability of a candidate row")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--min-seen-rows", flags->row_options.min_seen_rows, "--rows: trust a frame with this many rows seen")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  c->add_option("--min-explained", flags->row_options.min_explained_share,
                "--rows: ... and this share of the candidates' score on the lattice")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_flag("!--no-vegetation-rows", flags->row_options.vegetation_rows,
             "--rows: no candidates from the teacher's vegetation mask (classical crop rows)");
  c->add_flag("!--no-structure-rows", flags->row_options.structure_rows,
             "--rows: no candidates from the ground's structure (bare ridges)");
  c->add_option("--every", flags->row_options.every, "--rows: every Nth frame of the input")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--input-width", flags->input_width, "Width the teacher sees")->check(CLI::Range(32, 8192))->capture_default_str();
  AddPrecisionFlag(*c, flags->precision);
  AddThreadsFlag(*c, flags->threads);
  c->callback([flags, &exit_code] { exit_code = Run(*flags); });
}

}  // namespace agronav::cli

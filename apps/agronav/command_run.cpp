#include <cstdio>

#include <fmt/format.h>

#include "agronav/navigator.hpp"
#include "agronav/runner.hpp"
#include "agronav/threading.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct RunFlags {
  std::string input;
  std::string output = "agronav-out";
  std::string method;  // empty: the config's, else classical
  std::string config;
  std::string model;
  std::string line_kind;
  bool overlay_input = false;
  std::string seg_model;
  std::string line_model;
  std::string precision;
  int threads = 0;
  long long max_frames = -1;
  int repeat = 1;
  bool no_annotated = false;
  std::string tracking;  // empty: the config's, else auto
};

void PrintSummary(const RunSummary& s) {
  std::fprintf(stderr, "%s\n",
               fmt::format("{} frames: {} with a lane, {} without, {} unreadable; median ms: segmentation {:.1f}, "
                           "lines {:.1f}, total {:.1f}",
                           s.frames, s.ok, s.no_lane, s.errors, s.median.segmentation_ms, s.median.lines_ms,
                           s.median.total_ms)
                   .c_str());
  for (const std::string& message : s.error_messages) std::fprintf(stderr, "  skipped: %s\n", message.c_str());
  if (!s.end_note.empty()) std::fprintf(stderr, "  note: %s\n", s.end_note.c_str());
  if (!s.interrupted_run.empty())
    std::fprintf(stderr, "the leftovers of an interrupted run in the output directory were moved to %s\n",
                 s.interrupted_run.c_str());
  std::fprintf(stderr, "results: %s\n", s.results_path.c_str());
  if (!s.annotated_path.empty()) std::fprintf(stderr, "annotated: %s\n", s.annotated_path.c_str());
  std::fprintf(stderr, "report: %s\n", s.report_path.c_str());
}

int Run(const RunFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  NavigatorOptions navigation = flags.config.empty() ? NavigatorOptions{} : LoadNavigatorOptions(flags.config);
  if (!flags.tracking.empty()) navigation.tracking = ParseTracking(flags.tracking);
  PipelineOptions& options = navigation.pipeline;
  if (!flags.method.empty()) options.method = ParseMethod(flags.method);
  if (!flags.model.empty()) options.model = flags.model;
  if (!flags.line_kind.empty()) options.line_kind = flags.line_kind;
  if (flags.overlay_input) options.overlay_input = true;
  if (!flags.seg_model.empty()) options.seg_model = flags.seg_model;
  if (!flags.line_model.empty()) UseLineModel(options, flags.line_model, !flags.method.empty());
  if (!flags.precision.empty()) options.precision = ParsePrecision(flags.precision);
  Navigator navigator(navigation);
  const Pipeline& pipeline = navigator.pipeline();
  if (!pipeline.precision_notice().empty())
    std::fprintf(stderr, "agronav: note: %s\n", pipeline.precision_notice().c_str());

  RunOptions run;
  run.output_dir = flags.output;
  run.max_frames = flags.max_frames;
  run.repeat = flags.repeat;
  run.write_annotated = !flags.no_annotated;
  run.stop = CatchInterrupts();
  std::fprintf(stderr, "agronav run: %s -> %s (method %s%s, tracking %s, %d threads)\n", flags.input.c_str(),
               flags.output.c_str(), ToString(pipeline.options().method).c_str(),
               pipeline.options().overlay_input ? ", overlay input" : "", ToString(navigator.options().tracking).c_str(),
               threads);
  const RunSummary summary = RunNavigator(flags.input, navigator, run);
  PrintSummary(summary);
  if (summary.processed() == 0) {
    std::fprintf(stderr, "agronav: error: no frame of %s could be processed\n", flags.input.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void AddRunCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* run = app.add_subcommand(
      "run", "Detect the lane, centerline and steering in an image, a directory, a video file or a camera");
  run->add_option("-i,--input", flags->input, "Image file, directory of images, video file, or camera index (e.g. 0)")
      ->required();
  run->add_option("-o,--output", flags->output, "Output directory (results.jsonl, summary.json, report.html, annotated pictures or video)")
      ->capture_default_str();
  AddMethodFlags(*run, flags->method, flags->model, flags->line_kind);
  run->add_flag("--overlay-input", flags->overlay_input,
                "The frames are ready overlays (your own segmentation blended in): only the lines (--line-model, "
                "else crop rows) and the lane");
  run->add_option("--config", flags->config, "YAML pipeline options (see configs/run.yaml)")->check(CLI::ExistingFile);
  run->add_option("--seg-model", flags->seg_model, "Segmentation model for --method learned (agronav train seg)");
  run->add_option("--line-model", flags->line_model,
                  "Deep Hough line model (agronav train lines) for --method learned or classical; without one, crop "
                  "rows are voted on the mask");
  run->add_option("--max-frames", flags->max_frames, "Stop after this many frames (-1 = all)")->capture_default_str();
  run->add_option("--repeat", flags->repeat,
                  "Read a file or video input this many times over, frames numbered and timed on (a long run from a "
                  "short input: scripts/soak.sh)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  run->add_flag("--no-annotated", flags->no_annotated, "Write only results.jsonl, summary.json and report.html");
  run->add_option("--tracking", flags->tracking,
                  "Track the lane over time (a Kalman filter: outliers gated, dropouts coasted, records gain "
                  "\"tracking\", \"state\", \"stop_reason\"): auto (videos and cameras; each image file on its own), on, or off (every frame "
                  "alone). Default: the config's, else auto")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  AddPrecisionFlag(*run, flags->precision);
  AddThreadsFlag(*run, flags->threads);
  run->callback([flags, &exit_code] { exit_code = Run(*flags); });
}

}  // namespace agronav::cli

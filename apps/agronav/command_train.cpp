#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "agronav/line_detector.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/fused_blend.hpp"
#include "agronav/tools/fused_training.hpp"
#include "agronav/tools/line_training.hpp"
#include "agronav/tools/seg_training.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct TrainFlags {
  std::string config;
  std::string output;
  bool resume = false;
  int stop_after = -1;
  double minutes = 0;
  int threads = 0;
  // Data-parallel: each given flag overrides torchrun's variable.
  std::optional<int> world_size, rank, master_port;
  std::optional<std::string> master_addr;
  double group_timeout_s = DataParallel{}.timeout_s;
  bool synchronized_batch_norm = false;
  std::vector<std::string> leave_out;  // train fused: data-set kinds not trained on

  TrainRun Run() const {
    TrainRun run;
    run.resume = resume;
    run.stop_after = stop_after;
    run.stop_after_seconds = 60 * minutes;
    run.interrupt = CatchInterrupts();
    run.parallel = DataParallelFromEnvironment();
    if (world_size) run.parallel.world_size = *world_size;
    if (rank) run.parallel.rank = *rank;
    if (master_addr) run.parallel.master_addr = *master_addr;
    if (master_port) run.parallel.master_port = *master_port;
    run.parallel.timeout_s = group_timeout_s;
    run.parallel.synchronized_batch_norm = synchronized_batch_norm;
    return run;
  }
};

// " (rank R of W)" in a data-parallel run.
std::string RankNote(const TrainRun& run) {
  const DataParallel& p = run.parallel;
  return p.world_size > 1 ? " (rank " + std::to_string(p.rank) + " of " + std::to_string(p.world_size) + ")" : "";
}

// The summary, and the command's exit code.
int PrintSummary(const TrainSummary& s, const char* metric, const TrainRun& run) {
  if (s.interrupted)
    std::fprintf(stderr, "agronav train: interrupted after iteration %d; its checkpoint is kept: the same command with "
                         "--resume continues\n", s.iterations);
  if (run.parallel.rank != 0) {
    std::printf("trained %d iterations%s; rank 0 wrote the models and logs\n", s.iterations, RankNote(run).c_str());
    return s.interrupted ? kInterruptedExitCode : 0;
  }
  std::printf("trained %d iterations at %.1f images/s\n", s.iterations, s.images_per_second);
  if (!s.best_model.empty())
    std::printf("  best validation %s %.4f at iteration %d: %s\n", metric, s.best_metric, s.best_iteration,
                s.best_model.c_str());
  std::printf("  last model: %s\n  log: %s\n  curve: %s\n", s.last_model.c_str(), s.log.c_str(), s.curve.c_str());
  return s.interrupted ? kInterruptedExitCode : 0;
}

int TrainSeg(const TrainFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  const TrainRun run = flags.Run();
  SegTrainConfig config = LoadSegTrainConfig(flags.config);
  if (!flags.output.empty()) config.output_dir = flags.output;
  std::fprintf(stderr, "agronav train seg: %s, %s classes, %zu stage(s), batch %d of %dx%d, %d threads -> %s%s%s\n",
               config.architecture.c_str(), ToString(config.classes).c_str(), config.stages.size(), config.batch_size,
               config.crop_height, config.crop_width, threads, config.output_dir.c_str(), flags.resume ? " (resuming)" : "",
               RankNote(run).c_str());
  return PrintSummary(TrainSegmentation(config, run), "mIoU", run);
}

int TrainLineModel(const TrainFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  const TrainRun run = flags.Run();
  LineTrainConfig config = LoadLineTrainConfig(flags.config);
  if (!flags.output.empty()) config.output_dir = flags.output;
  std::fprintf(stderr, "agronav train lines: %s, %dx%d bins, %s input at %dx%d, batch %d, %d threads -> %s%s%s\n",
               config.backbone.c_str(), config.numangle, config.numrho, config.input_kind.c_str(), config.input.width,
               config.input.height, config.batch_size, threads, config.output_dir.c_str(),
               flags.resume ? " (resuming)" : "", RankNote(run).c_str());
  return PrintSummary(TrainLines(config, run), "mean F", run);
}

int TrainFusedModel(const TrainFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  const TrainRun run = flags.Run();
  FusedTrainConfig config = LoadFusedTrainConfig(flags.config);
  if (!flags.output.empty()) config.output_dir = flags.output;
  config.LeaveOut(flags.leave_out);
  std::string left_out;
  for (const std::string& kind : flags.leave_out) left_out += (left_out.empty() ? ", leaving out " : " and ") + kind;
  std::fprintf(stderr, "agronav train fused: %s, %zu source(s)%s, %dx%d bins, input %dx%d, batch %d, %d threads -> %s%s%s\n",
               config.architecture.c_str(), config.sources.size(), left_out.c_str(), config.numangle, config.numrho,
               config.input.width, config.input.height, config.batch_size, threads, config.output_dir.c_str(),
               flags.resume ? " (resuming)" : "", RankNote(run).c_str());
  return PrintSummary(TrainFused(config, run), "score (mean of row / boundary F and vegetation IoU)", run);
}

struct BlendFlags {
  std::string base, tuned, output;
  double share = 0.5;
};

int BlendModels(const BlendFlags& flags) {
  BlendFusedModels(flags.base, flags.tuned, flags.share, flags.output);
  std::printf("%s: %.3g of %s blended with %.3g of %s\n", flags.output.c_str(), 1 - flags.share, flags.base.c_str(),
              flags.share, flags.tuned.c_str());
  return 0;
}

void AddRunFlags(CLI::App& command, TrainFlags& flags) {
  command.add_option("-c,--config", flags.config, "YAML training config")->required()->check(CLI::ExistingFile);
  command.add_option("-o,--output", flags.output, "Output directory (overrides output_dir of the config)");
  command.add_flag("--resume", flags.resume, "Continue from <output>/checkpoint.pt exactly where it stopped");
  command.add_option("--stop-after", flags.stop_after, "End this run after N iterations (resume later with --resume)");
  command.add_option("--minutes", flags.minutes, "End this run after N minutes of training (resume later with --resume)")
      ->check(CLI::PositiveNumber);
  AddThreadsFlag(command, flags.threads);
  // Data-parallel training (defaults: torchrun's WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT).
  command.add_option("--world-size", flags.world_size, "Data-parallel: processes in the group (default: $WORLD_SIZE, else 1)")
      ->check(CLI::Range(1, 4096));
  command.add_option("--rank", flags.rank, "Data-parallel: this process's rank, 0 = the one that writes (default: $RANK, else 0)")
      ->check(CLI::NonNegativeNumber);
  command.add_option("--master-addr", flags.master_addr, "Data-parallel: rank 0's address (default: $MASTER_ADDR, else 127.0.0.1)");
  command.add_option("--master-port", flags.master_port, "Data-parallel: rank 0's port (default: $MASTER_PORT, else 29500)")
      ->check(CLI::Range(1, 65535));
  command.add_option("--group-timeout", flags.group_timeout_s,
                     "Data-parallel: seconds to wait for the other ranks (joining, each exchange) before failing")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command.add_flag("--synchronized-batch-norm", flags.synchronized_batch_norm,
                   "The group's BatchNorm arithmetic (float64 statistics) also in one process: reproduces a "
                   "data-parallel run to float rounding");
}

}  // namespace

void AddTrainCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* train = app.add_subcommand("train", "Train models");
  train->require_subcommand(1);
  CLI::App* seg = train->add_subcommand(
      "seg", "Train a segmentation network (architectures: " + KnownSegArchitectures() + "); see configs/train_seg_*.yaml");
  AddRunFlags(*seg, *flags);
  seg->callback([flags, &exit_code] { exit_code = TrainSeg(*flags); });
  CLI::App* lines = train->add_subcommand(
      "lines", "Train a Deep Hough Transform line network (backbones: " + KnownLineBackbones() +
                   "); see configs/train_lines_*.yaml");
  AddRunFlags(*lines, *flags);
  lines->callback([flags, &exit_code] { exit_code = TrainLineModel(*flags); });
  CLI::App* fused = train->add_subcommand(
      "fused", "Train the fused navigation network (segmentation + row and boundary lines in one pass); see "
               "configs/train_fused_*.yaml");
  AddRunFlags(*fused, *flags);
  fused->add_option("--leave-out", flags->leave_out,
                    "Data-set kind not to train on (crdld, synth, cwfid, peanut, ...; repeatable): a leave-one-set-out "
                    "run, scored on that set's validation entries");
  fused->callback([flags, &exit_code] { exit_code = TrainFusedModel(*flags); });
  auto blend_flags = std::make_shared<BlendFlags>();
  CLI::App* blend = train->add_subcommand(
      "blend", "Blend two fused models weight by weight, (1 - share) base + share tuned: a stage fine-tuned from "
               "the base keeps more of what the base knew (include/agronav/tools/fused_blend.hpp)");
  blend->add_option("--base", blend_flags->base, "The model the tuned one started from")->required()->check(CLI::ExistingFile);
  blend->add_option("--tuned", blend_flags->tuned, "The fine-tuned model")->required()->check(CLI::ExistingFile);
  blend->add_option("--share", blend_flags->share, "The tuned model's share of each weight")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  blend->add_option("-o,--output", blend_flags->output, "The blended model file to write")->required();
  blend->callback([blend_flags, &exit_code] { exit_code = BlendModels(*blend_flags); });
}

}  // namespace agronav::cli

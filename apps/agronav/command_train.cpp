#include <cstdio>

#include "agronav/seg_training.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/threading.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct TrainFlags {
  std::string config;
  std::string output;
  bool resume = false;
  int stop_after = -1;
  int threads = 0;
};

int TrainSeg(const TrainFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  SegTrainConfig config = LoadSegTrainConfig(flags.config);
  if (!flags.output.empty()) config.output_dir = flags.output;
  std::fprintf(stderr, "agronav train seg: %s, %s classes, %zu stage(s), batch %d of %dx%d, %d threads -> %s%s\n",
               config.architecture.c_str(), ToString(config.classes).c_str(), config.stages.size(), config.batch_size,
               config.crop_height, config.crop_width, threads, config.output_dir.c_str(), flags.resume ? " (resuming)" : "");
  SegTrainRun run;
  run.resume = flags.resume;
  run.stop_after = flags.stop_after;
  const SegTrainSummary s = TrainSegmentation(config, run);
  std::printf("trained %d iterations at %.1f images/s\n", s.iterations, s.images_per_second);
  if (!s.best_model.empty())
    std::printf("  best validation mIoU %.4f at iteration %d: %s\n", s.best_miou, s.best_iteration, s.best_model.c_str());
  std::printf("  last model: %s\n  log: %s\n  curve: %s\n", s.last_model.c_str(), s.log.c_str(), s.curve.c_str());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<TrainFlags>();
  CLI::App* train = app.add_subcommand("train", "Train models");
  train->require_subcommand(1);
  CLI::App* seg = train->add_subcommand(
      "seg", "Train a segmentation network (architectures: " + KnownSegArchitectures() + "); see configs/train_seg_*.yaml");
  seg->add_option("-c,--config", flags->config, "YAML training config")->required()->check(CLI::ExistingFile);
  seg->add_option("-o,--output", flags->output, "Output directory (overrides output_dir of the config)");
  seg->add_flag("--resume", flags->resume, "Continue from <output>/checkpoint.pt exactly where it stopped");
  seg->add_option("--stop-after", flags->stop_after, "End this run after N iterations (resume later with --resume)");
  AddThreadsFlag(*seg, flags->threads);
  seg->callback([flags, &exit_code] { exit_code = TrainSeg(*flags); });
}

}  // namespace agronav::cli

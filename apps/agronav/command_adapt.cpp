#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "agronav/threading.hpp"
#include "agronav/tools/adaptation.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct AdaptFlags {
  std::string input, output, model, config = "configs/adapt.yaml";
  std::optional<double> minutes;
  std::vector<std::string> leave_out;
  bool resume = false;
  int threads = 0;
};

int Run(const AdaptFlags& flags) {
  ConfigureThreads(flags.threads);
  AdaptOptions options = LoadAdaptOptions(flags.config);
  options.input = flags.input;
  options.output_dir = flags.output;
  options.base_model = flags.model;
  if (flags.minutes) options.minutes = *flags.minutes;
  options.resume = flags.resume;
  options.interrupt = CatchInterrupts();
  if (!flags.leave_out.empty()) options.training.LeaveOut(flags.leave_out);
  const AdaptReport r = Adapt(options);
  std::printf("%s: %lld frames (%lld adapt, %lld check)\n", flags.input.c_str(), r.frames, r.adapt_frames,
              r.check_frames);
  for (size_t i = 0; i < r.rounds.size(); ++i) {
    const AdaptRound& round = r.rounds[i];
    std::printf("  round %zu: %d of %d adaptation frames trusted", i + 1, round.pseudo.kept, round.pseudo.frames);
    if (round.trained) std::printf(", %d iterations in %.1f min", round.iterations, round.train_seconds / 60);
    std::printf("\n");
  }
  for (const AdaptCandidate& c : r.candidates)
    std::printf("  judged: %s, %lld of %lld check frames with a lane: %s\n",
                c.share == 1 ? "the adapted model" : fmt::format("blended {:.2f} with the base", c.share).c_str(),
                c.measures.lane_frames, c.measures.frames, c.decision.keep_adapted ? "kept" : "refused");
  std::printf("  %s: %s\n", r.decision.keep_adapted ? "adapted model kept" : "the base stays",
              r.decision.reason.c_str());
  if (!r.model.empty()) std::printf("  model: %s (agronav run --model %s)\n", r.model.c_str(), r.model.c_str());
  std::printf("  card: %s\n  report: %s\n", r.card.c_str(), r.report.c_str());
  return 0;
}

}  // namespace

void AddAdaptCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<AdaptFlags>();
  CLI::App* c = app.add_subcommand(
      "adapt", "A model for your own field from an unlabelled drive through it: the base model labels the rows it "
               "is sure of, a stage learns them, and it is kept only if it drives the rest of the drive better");
  c->add_option("-i,--input", flags->input, "A video or a folder of frames of the field, in time order")
      ->required()
      ->check(CLI::ExistingPath);
  c->add_option("-o,--output", flags->output, "Output directory (model.agronav, model.md, report.html, checkpoints/)")
      ->required();
  c->add_option("--model", flags->model, "Base fused model (default: the bundled default model)")
      ->check(CLI::ExistingFile);
  c->add_option("--minutes", flags->minutes, "Training time at most (default: the config's)")
      ->check(CLI::PositiveNumber);
  c->add_option("-c,--config", flags->config, "YAML adaptation config (the replay recipe, the rules)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  c->add_option("--leave-out", flags->leave_out,
                "Drop the replay's sources of this data-set kind (repeatable): to measure adaptation to a set the "
                "base never saw, e.g. crdld with a base trained without it");
  c->add_flag("--resume", flags->resume,
              "Continue an interrupted adaptation (Ctrl-C, a crash) in the output directory, repeating nothing done");
  AddThreadsFlag(*c, flags->threads);
  c->callback([flags, &exit_code] { exit_code = Run(*flags); });
}

}  // namespace agronav::cli

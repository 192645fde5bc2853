#include <cstdio>

#include "agronav/seg_benchmark.hpp"
#include "agronav/threading.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct BenchFlags {
  int threads = 0;
  int repeats = 10;
  bool no_training = false;
  std::vector<std::string> architectures;
};

int BenchSeg(const BenchFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  SegBenchmarkOptions options;
  options.repeats = flags.repeats;
  options.training = !flags.no_training;
  options.architectures = flags.architectures;
  std::printf("segmentation networks, %d threads, median of %d runs (8 classes, random weights)\n", threads, flags.repeats);
  std::printf("%-28s %10s %12s %13s %22s\n", "architecture", "params", "640x360 ms", "1280x720 ms", "train img/s (256, b8)");
  for (const SegBenchmarkRow& r : RunSegBenchmark(options))
    std::printf("%-28s %10lld %12.2f %13.2f %22.1f\n", r.architecture.c_str(), r.parameters, r.ms_640x360, r.ms_1280x720,
                r.train_images_per_second);
  return 0;
}

}  // namespace

void AddBenchCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<BenchFlags>();
  CLI::App* bench = app.add_subcommand("bench", "Measure speed");
  bench->require_subcommand(1);
  CLI::App* seg = bench->add_subcommand("seg", "Inference ms/frame at 640x360 and 1280x720, training images/s");
  seg->add_option("--repeats", flags->repeats, "Timed runs per case")->check(CLI::Range(1, 1000))->capture_default_str();
  seg->add_option("--architecture", flags->architectures, "Only these architectures (repeatable)");
  seg->add_flag("--no-training", flags->no_training, "Skip the training measurement");
  AddThreadsFlag(*seg, flags->threads);
  seg->callback([flags, &exit_code] { exit_code = BenchSeg(*flags); });
}

}  // namespace agronav::cli

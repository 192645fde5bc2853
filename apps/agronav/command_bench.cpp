#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "agronav/cpu_isa.hpp"
#include "agronav/precision.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/line_benchmark.hpp"
#include "agronav/tools/pipeline_benchmark.hpp"
#include "agronav/tools/seg_benchmark.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct BenchFlags {
  int threads = 0;
  int repeats = 10;
  bool no_training = false;
  bool no_bf16 = false;
  bool no_int8 = false;
  int profile_top = 0;  // seg: operators listed per network and precision (0: no profile)
  std::vector<std::string> networks;  // architectures (seg) or backbones (lines); empty: all
};

void AddBenchFlags(CLI::App& command, BenchFlags& flags, const std::string& network_flag, const std::string& what) {
  command.add_option("--repeats", flags.repeats, "Timed runs per case")->check(CLI::Range(1, 1000))->capture_default_str();
  command.add_option(network_flag, flags.networks, "Only these " + what + " (repeatable)");
  command.add_flag("--no-training", flags.no_training, "Skip the training measurement");
  command.add_flag("--no-bf16", flags.no_bf16, "Skip the bf16 inference measurement");
  AddThreadsFlag(command, flags.threads);
}

// The kernels in use, and why a bf16 or int8 column is empty: emulated bf16
// (50-100x slower) or int8 without dot products would not be the speed the
// product runs at on this route (precision.hpp).
std::string KernelNote(bool bf16_asked, bool int8_asked) {
  const char* capability = std::getenv("ATEN_CPU_CAPABILITY");
  std::string note = std::string("; element-wise kernels: ") + (capability ? capability : "libtorch's default");
  if (bf16_asked)
    note += CpuHasBFloat16() ? "; bf16 on the CPU's bfloat16 units" : "; no bfloat16 units on this route: bf16 not timed";
  if (int8_asked && !CpuHasInt8DotProducts()) note += "; no int8 dot products on this route: int8 not timed";
  return note;
}

void PrintOperators(const std::vector<OperatorTime>& operators, int top) {
  std::printf("%-40s %9s %7s\n", "operator", "ms", "calls");
  for (size_t i = 0; i < operators.size() && i < static_cast<size_t>(top); ++i)
    std::printf("%-40s %9.2f %7.0f\n", operators[i].name.c_str(), operators[i].self_ms, operators[i].calls);
}

int BenchSeg(const BenchFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  SegBenchmarkOptions options;
  options.repeats = flags.repeats;
  options.training = !flags.no_training;
  options.architectures = flags.networks;
  options.bfloat16 = !flags.no_bf16 && CpuHasBFloat16();
  options.int8 = !flags.no_int8 && CpuHasInt8DotProducts();
  options.profile = flags.profile_top > 0;
  std::printf("segmentation networks, %d threads, median of %d runs (8 classes, random weights)%s\n", threads,
              flags.repeats, KernelNote(!flags.no_bf16, !flags.no_int8).c_str());
  std::printf("%-28s %10s %12s %13s %11s %14s %11s %14s %22s\n", "architecture", "params", "640x360 ms",
              "1280x720 ms", "bf16 640", "bf16 1280", "int8 640", "int8 1280", "train img/s (256, b8)");
  const std::vector<SegBenchmarkRow> rows = RunSegBenchmark(options);
  for (const SegBenchmarkRow& r : rows)
    std::printf("%-28s %10lld %12.2f %13.2f %11.2f %14.2f %11.2f %14.2f %22.1f\n", r.architecture.c_str(), r.parameters,
                r.ms_640x360, r.ms_1280x720, r.ms_640x360_bf16, r.ms_1280x720_bf16, r.ms_640x360_int8,
                r.ms_1280x720_int8, r.train_images_per_second);
  if (options.int8)
    std::printf("int8: MobileNetV3 networks only (0.00 for others), calibrated on the timed input%s\n",
                CpuHasBFloat16() ? "; their float layers in bf16" : "; their float layers in fp32");
  for (const SegBenchmarkRow& r : rows)
    for (size_t p = 0; p < r.profiles.size(); ++p) {
      std::printf("\n%s at 640x360, %s: operator self times per frame (libtorch profiler, %d runs)\n",
                  r.architecture.c_str(), ToString(r.precisions[p]).c_str(), flags.repeats);
      PrintOperators(r.profiles[p], flags.profile_top);
    }
  return 0;
}

int BenchLines(const BenchFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  LineBenchmarkOptions options;
  options.repeats = flags.repeats;
  options.training = !flags.no_training;
  options.backbones = flags.networks;
  options.bfloat16 = !flags.no_bf16 && CpuHasBFloat16();
  std::printf("Deep Hough line networks at %dx%d, %dx%d bins, %d threads, median of %d runs (random weights)%s\n",
              options.input.width, options.input.height, options.numangle, options.numrho, threads, flags.repeats,
              KernelNote(!flags.no_bf16, false).c_str());
  const std::vector<LineBenchmarkRow> rows = RunLineBenchmark(options);
  std::printf("%-12s %10s %10s %14s %10s %14s %18s\n", "backbone", "params", "ms/frame", "DHT fwd ms", "DHT share",
              "bf16 ms/frame", "train img/s (b8)");
  for (const LineBenchmarkRow& r : rows)
    std::printf("%-12s %10lld %10.2f %14.2f %9.1f%% %14.2f %18.1f\n", r.backbone.c_str(), r.parameters, r.ms_per_frame,
                r.dht_forward_ms, 100 * r.dht_share, r.ms_per_frame_bf16, r.train_images_per_second);
  std::printf("\nDHT operator per level (batch 1)\n%-12s %-6s %12s %8s %7s %11s %12s\n", "backbone", "level", "feature",
              "channels", "numrho", "forward ms", "backward ms");
  for (const LineBenchmarkRow& r : rows)
    for (const DhtLevelTiming& t : r.levels)
      std::printf("%-12s %-6s %12s %8d %7d %11.3f %12.3f\n", r.backbone.c_str(), t.level.c_str(),
                  (std::to_string(t.height) + "x" + std::to_string(t.width)).c_str(), t.channels, t.numrho,
                  t.forward_ms, t.backward_ms);
  return 0;
}

struct PipelineBenchFlags {
  std::string input = std::string(AGRONAV_DEFAULT_FIELD_FRAMES);
  int frames = 100;
  int threads = 2;
  int profile_top = 0;  // operators listed per frame size (0: no profile)
  std::string method, model, line_kind, config, precision;
};

int BenchPipeline(const PipelineBenchFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  PipelineBenchmarkOptions options;
  options.input = flags.input;
  options.frames = flags.frames;
  if (!flags.config.empty()) options.pipeline = LoadPipelineOptions(flags.config);
  if (!flags.method.empty()) options.pipeline.method = ParseMethod(flags.method);
  if (!flags.model.empty()) options.pipeline.model = flags.model;
  if (!flags.line_kind.empty()) options.pipeline.line_kind = flags.line_kind;
  if (!flags.precision.empty()) options.pipeline.precision = ParsePrecision(flags.precision);
  options.pipeline.precision = RunnablePrecision(options.pipeline.precision);
  options.profile = flags.profile_top > 0;
  std::printf("pipeline, method %s, %s, %d threads, %d frames of %s (decoded before timing)\n%s%s\n",
              ToString(options.pipeline.method).c_str(), ToString(options.pipeline.precision).c_str(), threads,
              flags.frames, flags.input.c_str(), IsaReport().c_str(), KernelNote(false, false).c_str());
  std::printf("%-10s %8s %16s %16s %16s %8s %8s\n", "frame", "frames", "segmentation ms", "lines+lane ms",
              "total ms", "FPS", "lanes");
  const std::vector<PipelineBenchmarkRow> rows = RunPipelineBenchmark(options);
  for (const PipelineBenchmarkRow& r : rows)
    std::printf("%-10s %8d %16s %16s %16s %8.1f %8d\n", fmt::format("{}x{}", r.size.width, r.size.height).c_str(),
                r.frames, fmt::format("{:.2f} (p90 {:.2f})", r.segmentation.median_ms, r.segmentation.p90_ms).c_str(),
                fmt::format("{:.2f} (p90 {:.2f})", r.lines.median_ms, r.lines.p90_ms).c_str(),
                fmt::format("{:.2f} (p90 {:.2f})", r.total.median_ms, r.total.p90_ms).c_str(), r.frames_per_second,
                r.with_lane);
  std::printf("medians over the frames; FPS = 1000 / median total; the route: AGRONAV_ISA=portable|avx2|avx512\n");
  for (const PipelineBenchmarkRow& r : rows)
    if (!r.operators.empty()) {
      std::printf("\n%dx%d: operator self times per frame (libtorch profiler, %d frames)\n", r.size.width,
                  r.size.height, r.frames);
      PrintOperators(r.operators, flags.profile_top);
    }
  return 0;
}

}  // namespace

void AddBenchCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<BenchFlags>();
  CLI::App* bench = app.add_subcommand("bench", "Measure speed");
  bench->require_subcommand(1);
  CLI::App* seg = bench->add_subcommand("seg", "Inference ms/frame at 640x360 and 1280x720, training images/s");
  AddBenchFlags(*seg, *flags, "--architecture", "architectures");
  seg->add_flag("--no-int8", flags->no_int8, "Skip the int8 inference measurement");
  seg->add_option("--profile", flags->profile_top,
                  "Also list the N slowest operators at 640x360 (libtorch's profiler, self times)")
      ->check(CLI::NonNegativeNumber);
  seg->callback([flags, &exit_code] { exit_code = BenchSeg(*flags); });
  CLI::App* lines = bench->add_subcommand(
      "lines", "DHT operator forward / backward per level, line network ms/frame at 400x400, training images/s");
  AddBenchFlags(*lines, *flags, "--backbone", "backbones");
  lines->callback([flags, &exit_code] { exit_code = BenchLines(*flags); });
  auto pipeline_flags = std::make_shared<PipelineBenchFlags>();
  CLI::App* pipeline = bench->add_subcommand(
      "pipeline", "The whole frame of `run` (decode excluded) at 640x360 and 1280x720, per stage, on real field frames");
  pipeline->add_option("-i,--input", pipeline_flags->input, "Frames to time: a directory, a video or an image")
      ->capture_default_str();
  pipeline->add_option("--frames", pipeline_flags->frames, "Timed frames per size")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  pipeline->add_option("--config", pipeline_flags->config, "YAML pipeline options (configs/run.yaml)")
      ->check(CLI::ExistingFile);
  AddMethodFlags(*pipeline, pipeline_flags->method, pipeline_flags->model, pipeline_flags->line_kind);
  AddPrecisionFlag(*pipeline, pipeline_flags->precision);
  pipeline->add_option("--threads", pipeline_flags->threads, "Worker threads (the goals are for 2)")
      ->check(CLI::Range(0, MaxThreads()))
      ->capture_default_str();
  pipeline->add_option("--profile", pipeline_flags->profile_top,
                       "Also list the N slowest operators per frame size (libtorch's profiler, self times)")
      ->check(CLI::NonNegativeNumber);
  pipeline->callback([pipeline_flags, &exit_code] { exit_code = BenchPipeline(*pipeline_flags); });
}

}  // namespace agronav::cli

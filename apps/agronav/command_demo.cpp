#include <cstdio>
#include <filesystem>

#include "agronav/pipeline.hpp"
#include "agronav/runner.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/synth.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace fs = std::filesystem;
namespace {

struct DemoFlags {
  std::string output = "agronav-demo";
  int frames = 40;
  int threads = 0;
};

int Demo(const DemoFlags& flags) {
  const int threads = ConfigureThreads(flags.threads);
  const fs::path out(flags.output);
  std::fprintf(stderr, "agronav demo: rendering a field scene (%d frames) into %s (%d threads)\n", flags.frames,
               (out / "input").c_str(), threads);
  const DemoInputs inputs = WriteDemoInputs((out / "input").string(), flags.frames, {640, 360});
  Navigator navigator(NavigatorOptions{});

  RunOptions run;
  run.output_dir = (out / "image").string();
  const RunSummary image = RunNavigator(inputs.image, navigator, run);
  run.output_dir = (out / "video").string();
  navigator.Reset();
  const RunSummary video = RunNavigator(inputs.video, navigator, run);

  std::printf("\nagronav demo done.\n");
  std::printf("  still frame: %s -> %s (lane found: %s)\n", inputs.image.c_str(), image.annotated_path.c_str(),
              image.ok ? "yes" : "no");
  std::printf("  video:       %s -> %s (%lld of %lld frames with a lane, median %.1f ms/frame)\n",
              inputs.video.c_str(), video.annotated_path.c_str(), video.ok, video.frames, video.median.total_ms);
  std::printf("  per-frame records: %s and %s\n", image.results_path.c_str(), video.results_path.c_str());
  std::printf("\nOn your own data:\n  agronav run --input photo.jpg --output out/\n"
              "  agronav run --input frames_dir/ --output out/\n  agronav run --input field.mp4 --output out/\n"
              "  agronav run --input 0 --output out/   (camera 0; Ctrl-C stops)\n");
  return image.processed() > 0 && video.processed() > 0 ? 0 : 1;
}

}  // namespace

void AddDemoCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<DemoFlags>();
  CLI::App* demo =
      app.add_subcommand("demo", "Render a small field scene and run the pipeline on it (a still frame and a video)");
  demo->add_option("-o,--output", flags->output, "Output directory")->capture_default_str();
  demo->add_option("--frames", flags->frames, "Frames of the demo video")->check(CLI::Range(1, 10000))->capture_default_str();
  AddThreadsFlag(*demo, flags->threads);
  demo->callback([flags, &exit_code] { exit_code = Demo(*flags); });
}

}  // namespace agronav::cli

#include <cstdio>
#include <vector>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/segmenter.hpp"
#include "agronav/threading.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct QuantizeFlags {
  std::string model, input, out;
  int frames = 32;
  int input_width = 640;
  int threads = 0;
};

// Up to `count` frames spread evenly over the source (its first ones where
// the length is unknown); unreadable ones are skipped, as `run` does.
std::vector<cv::Mat> CalibrationFrames(const std::string& input, int count) {
  const auto source = OpenFrameSource(input);
  const long long total = source->Total();
  const long long every = total > count ? total / count : 1;
  std::vector<cv::Mat> frames;
  FrameItem item;
  while (static_cast<int>(frames.size()) < count && source->Next(item)) {
    if (item.index % every != 0) continue;
    if (!item.error.empty()) {
      std::fprintf(stderr, "skipped %s: %s\n", item.source.c_str(), item.error.c_str());
      continue;
    }
    frames.push_back(item.bgr.clone());
  }
  if (frames.empty()) throw InputError(input + ": no readable frame to calibrate on");
  return frames;
}

int Run(const QuantizeFlags& flags) {
  ConfigureThreads(flags.threads);
  const std::vector<cv::Mat> frames = CalibrationFrames(flags.input, flags.frames);
  const int layers = QuantizeSegModel(flags.model, frames, flags.input_width, flags.out);
  std::printf("%s: %d int8 layers calibrated on %zu frames of %s at width %d\n", flags.out.c_str(), layers,
              frames.size(), flags.input.c_str(), flags.input_width);
  std::printf("  run it with --precision int8\n");
  return 0;
}

}  // namespace

void AddQuantizeCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<QuantizeFlags>();
  CLI::App* c = app.add_subcommand(
      "quantize", "Calibrate a segmentation model for int8 inference (--precision int8) on frames like those it will see");
  c->add_option("--model", flags->model, "Segmentation model file (agronav train seg)")->required()->check(CLI::ExistingFile);
  c->add_option("-i,--input", flags->input, "Calibration frames: an image, a directory of images or a video file")
      ->required();
  c->add_option("--out", flags->out, "The calibrated model file to write")->required();
  c->add_option("--frames", flags->frames, "At most this many frames, spread over the input")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--input-width", flags->input_width, "Width the network sees (as in run)")
      ->check(CLI::Range(32, 8192))
      ->capture_default_str();
  AddThreadsFlag(*c, flags->threads);
  c->callback([flags, &exit_code] { exit_code = Run(*flags); });
}

}  // namespace agronav::cli

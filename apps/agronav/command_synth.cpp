#include <cstdio>

#include "agronav/error.hpp"
#include "agronav/threading.hpp"
#include "agronav/tools/synth.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct SynthFlags {
  int count = 100;
  std::string out;
  std::string preset = "mixed";
  std::string field = "row-crop";
  std::uint32_t seed = 1;
  std::string size = "640x360";
  bool sequence = false;
  double fps = 10;
  bool hazards = false;
  std::vector<std::string> textures;
  double lens_distortion = 0;
  int threads = 0;
};

ImageSize ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 32 || h < 32 ||
      w > 8192 || h > 8192)
    throw ConfigError("size '" + text + "': expected WxH, each 32..8192, e.g. 640x360");
  return {w, h};
}

int Synth(const SynthFlags& flags) {
  ConfigureThreads(flags.threads);
  SynthOptions options;
  options.output_dir = flags.out;
  options.count = flags.count;
  options.preset = ParsePreset(flags.preset);
  options.field = ParseFieldKind(flags.field);
  options.seed = flags.seed;
  options.size = ParseSize(flags.size);
  options.sequence = flags.sequence;
  options.fps = flags.fps;
  options.hazards = flags.hazards;
  options.textures = flags.textures;
  options.lens_distortion = flags.lens_distortion;
  const int written = WriteSynthDataset(options);
  std::printf("%d %s %s %s written to %s (seed %u)\n", written, flags.preset.c_str(), flags.field.c_str(),
              flags.sequence ? "sequence frames" : "images", flags.out.c_str(), flags.seed);
  std::printf("  read them as agroscapes:%s (classes), synth:%s (lane boundaries), synth-rows:%s (row lines)\n",
              flags.out.c_str(), flags.out.c_str(), flags.out.c_str());
  return 0;
}

}  // namespace

void AddSynthCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<SynthFlags>();
  CLI::App* synth = app.add_subcommand("synth", "Render synthetic crop fields with exact ground truth");
  synth->add_option("--count", flags->count, "Images (or frames with --sequence)")->check(CLI::Range(1, 1000000))->capture_default_str();
  synth->add_option("--out", flags->out, "Output directory (resumes a set made with the same options)")->required();
  synth->add_option("--preset", flags->preset, "Camera: ground (UGV, hand-held), aerial (UAV), mixed (half each) or cab (tractor cab, tall robot: the horizon in view)")
      ->check(CLI::IsMember({"ground", "aerial", "mixed", "cab"}))
      ->capture_default_str();
  synth->add_option("--field", flags->field,
                    "Field: row-crop (green rows, mid-season), ridges (bare ridges and furrows), seedlings (on residue), "
                    "canopy (closed), mulch (raised beds under plastic), vineyard (canopy walls on trunks and posts; "
                    "orchards alike), track (a dirt track between hedges) or mixed (each image one of them)")
      ->check(CLI::IsMember({"row-crop", "ridges", "seedlings", "canopy", "mulch", "vineyard", "track", "mixed"}))
      ->capture_default_str();
  synth->add_option("--seed", flags->seed, "Seed: the same seed gives the same set")->capture_default_str();
  synth->add_option("--size", flags->size, "Image size WxH")->capture_default_str();
  synth->add_flag("--sequence", flags->sequence, "One smooth drive along a lane (frames + sequence.mp4)");
  synth->add_option("--fps", flags->fps, "Frame rate of a sequence")->check(CLI::Range(1.0, 120.0))->capture_default_str();
  synth->add_flag("--hazards", flags->hazards,
                  "A person or a vehicle in or near the camera's path in every image (teaches and tests the stops)")
      ->excludes("--sequence");
  synth->add_option("--textures", flags->textures,
                    "Texture soil and leaves with patches cut from a segmentation data set's training split "
                    "(KIND:PATH:SPLIT, repeatable; e.g. cwfid:../shared/data/cwfid:train); none: procedural surfaces");
  synth->add_option("--lens-distortion", flags->lens_distortion,
                    "Wide lenses: each image's barrel distortion k1 drawn in [-K, 0] (0: a pinhole camera)")
      ->check(CLI::Range(0.0, 0.2))
      ->capture_default_str();
  AddThreadsFlag(*synth, flags->threads);
  synth->callback([flags, &exit_code] { exit_code = Synth(*flags); });
}

}  // namespace agronav::cli

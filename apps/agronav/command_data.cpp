#include <cstdio>

#include "agronav/image_io.hpp"
#include "agronav/tools/contact_sheet.hpp"
#include "agronav/tools/datasets.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct PreviewFlags {
  std::string dataset;
  std::string output = "preview.jpg";
  int count = 12;
  int columns = 4;
  int tile_width = 320;
};

bool IsLineKind(const std::string& kind) {
  return kind == "crdld" || kind == "sel" || kind == "nkl" || kind == "synth" || kind == "synth-rows" ||
         kind == "pseudo-rows";
}

int Preview(const PreviewFlags& flags) {
  const DatasetSpec spec = ParseDatasetSpec(flags.dataset);
  cv::Mat sheet;
  size_t size = 0;
  if (IsLineKind(spec.kind)) {
    const auto data = OpenLineDataset(spec);
    size = data->size();
    sheet = PreviewLineDataset(*data, flags.count, flags.columns, flags.tile_width);
  } else {
    const auto data = OpenSegDataset(spec);
    size = data->size();
    sheet = PreviewSegDataset(*data, flags.count, flags.columns, flags.tile_width);
  }
  WriteImageAtomic(flags.output, sheet);
  std::printf("%s: %zu samples; preview of %d written to %s\n", flags.dataset.c_str(), size,
              std::min<int>(flags.count, static_cast<int>(size)), flags.output.c_str());
  return 0;
}

}  // namespace

void AddDataCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<PreviewFlags>();
  CLI::App* data = app.add_subcommand("data", "Inspect data sets");
  data->require_subcommand(1);
  CLI::App* preview = data->add_subcommand("preview", "Contact sheet of samples with their annotations drawn");
  preview->add_option("-d,--dataset", flags->dataset, "Data set KIND:PATH[:SPLIT] (see agronav eval --help)")->required();
  preview->add_option("-o,--output", flags->output, "Picture to write (.jpg or .png)")->capture_default_str();
  preview->add_option("--count", flags->count, "Samples, spread over the set")->check(CLI::Range(1, 400))->capture_default_str();
  preview->add_option("--columns", flags->columns, "Tiles per row")->check(CLI::Range(1, 20))->capture_default_str();
  preview->add_option("--tile-width", flags->tile_width, "Tile width in pixels")->check(CLI::Range(32, 2000))->capture_default_str();
  preview->callback([flags, &exit_code] { exit_code = Preview(*flags); });
}

}  // namespace agronav::cli

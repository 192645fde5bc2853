#include <cstdio>

#include "agronav/pipeline.hpp"
#include "agronav/tools/model_export.hpp"
#include "commands.hpp"

namespace agronav::cli {
namespace {

struct ExportFlags {
  std::string model, format = "torchscript", output;
};

int Run(const ExportFlags& flags) {
  const std::string model = flags.model.empty() ? DefaultModelPath() : flags.model;
  ExportTorchScript(model, flags.output);
  std::printf("%s: TorchScript of %s\n  torch.jit.load(\"%s\")(rgb) -> (class logits, Hough logits); rgb: "
              "[1, 3, H, W] float RGB in [0, 1] (include/agronav/tools/model_export.hpp)\n",
              flags.output.c_str(), model.c_str(), flags.output.c_str());
  return 0;
}

}  // namespace

void AddExportCommand(CLI::App& app, int& exit_code) {
  auto flags = std::make_shared<ExportFlags>();
  CLI::App* c = app.add_subcommand("export", "Write a fused model as a TorchScript module (torch.jit.load in Python)");
  c->add_option("--model", flags->model, "Fused model file; default: the shipped default model")
      ->check(CLI::ExistingFile);
  c->add_option("--format", flags->format, "Output format")->check(CLI::IsMember({"torchscript"}))->capture_default_str();
  c->add_option("-o,--output", flags->output, "The module file to write (.pt)")->required();
  c->callback([flags, &exit_code] { exit_code = Run(*flags); });
}

}  // namespace agronav::cli

// The flags that several commands share (commands.hpp).
#include <cstdio>

#include <fmt/format.h>

#include "agronav/threading.hpp"
#include "commands.hpp"

namespace agronav::cli {

void AddThreadsFlag(CLI::App& command, int& threads) {
  command
      .add_option("--threads", threads,
                  fmt::format("Worker threads for libtorch and OpenCV (0 = all cores; at most {})", MaxThreads()))
      ->default_val(0)
      ->check(CLI::Range(0, MaxThreads()));
}

Precision RunnablePrecision(Precision requested) {
  std::string notice;
  const Precision runs = PrecisionThisCpuRuns(requested, &notice);
  if (!notice.empty()) std::fprintf(stderr, "agronav: note: %s\n", notice.c_str());
  return runs;
}

void AddMethodFlags(CLI::App& command, std::string& method, std::string& model, std::string& line_kind) {
  command
      .add_option("--method", method,
                  "fused (one network: segmentation and lines; the default, with --model), classical (excess green, "
                  "crop rows; --line-model for learned lines on its overlay) or learned (--seg-model, then lines on "
                  "its overlay: the paper's two networks). Default: the config's, else fused (classical when only "
                  "--line-model is given)")
      ->check(CLI::IsMember({"fused", "learned", "classical"}));
  command.add_option("--model", model,
                     "Fused model (agronav train fused) for --method fused; default: "
                     "models/nav-fused-mobilenetv3-small-os16-hough-context.agronav or $AGRONAV_MODEL");
  command
      .add_option("--line-kind", line_kind,
                  "Which of the fused model's lines bound the lane: row (crop-row centres) or boundary (crop / ground "
                  "edges). Default: the config's, else the model's")
      ->check(CLI::IsMember({"row", "boundary"}));
}

void AddPrecisionFlag(CLI::App& command, std::string& precision) {
  command
      .add_option("--precision", precision,
                  "Network arithmetic: fp32; bf16 (faster on CPUs with bfloat16 units); int8 (a model calibrated by "
                  "`agronav quantize`; fastest on CPUs with AVX-512 VNNI). Default: the config's, else fp32")
      ->check(CLI::IsMember({"fp32", "bf16", "int8"}));
}

}  // namespace agronav::cli

// Internal: what an adaptation has done so far, kept in its output
// directory (progress.json) after each step, so that --resume after Ctrl-C
// or a crash repeats none of it: the base's measures, and for each round
// its labels and how far its stage got.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "agronav/tools/adaptation.hpp"

namespace agronav {

struct AdaptRoundProgress {
  AdaptRound round;
  bool labelled = false;  // round-N/pseudo is complete
  bool finished = false;  // its stage ended (schedule or time), or it trusted too few frames to train
};

struct AdaptProgress {
  std::string base_model, input;  // a resume must name the same
  std::optional<AdaptMeasures> base;
  std::string annotated_base;     // the base's check run's annotated frames
  std::vector<AdaptRoundProgress> rounds;
};

// Throws InputError naming the file for one that cannot be read or parsed.
AdaptProgress ReadAdaptProgress(const std::string& path);
// Atomically (a crash leaves the previous one).
void WriteAdaptProgress(const AdaptProgress& progress, const std::string& path);

}  // namespace agronav

// What every `agronav train ...` run shares: how a run is driven, and what
// it leaves behind.
#pragma once

#include <string>

namespace agronav {

struct TrainRun {
  bool resume = false;       // continue from <output_dir>/checkpoint.pt (same config only)
  int stop_after = -1;       // end this run after so many iterations (a checkpoint is kept); -1: train to the end
  bool show_progress = true;
};

struct TrainSummary {
  int iterations = 0;        // done so far (all runs of this output directory)
  double best_metric = 0;    // the validation metric of the best model
  int best_iteration = 0;
  std::string best_model;    // output_dir/best.agronav (empty without validation)
  std::string last_model;    // output_dir/last.agronav
  std::string log;           // output_dir/train_log.csv
  std::string curve;         // output_dir/training_curve.png
  double images_per_second = 0;
};

}  // namespace agronav

// Internal: the training loop that every trainer runs. The trainer supplies
// its batches (a pure function of stage and iteration, prepared one ahead in
// a worker thread), its step, its validation and its model file; the loop
// does the rest: checkpoints with a config fingerprint and exact resume, the
// best and the last model, the CSV log and curve, and the progress bar.
// In a data-parallel run (`group`) every rank runs the loop: the trainer's
// batches are its rank's shard and its step sums the gradients over the
// group (data_parallel.hpp); the loop starts every rank from rank 0's state
// (resumed or new), synchronises BatchNorm and dropout over the group, and
// validates and writes only on rank 0.
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "agronav/tools/training.hpp"
#include "tools/train/data_parallel.hpp"

namespace agronav {

struct LoopStage {
  std::string name;
  int iterations = 0;
};

struct StepResult {
  bool trained = false;  // false: the batch had nothing to learn from (no loss counted)
  double loss = 0;
  double lr = 0;
};

struct TrainingTask {
  std::string title;          // progress bar label, e.g. "train seg"
  std::string metric;         // validation column, e.g. "val_miou"
  std::string fingerprint;    // everything that shapes the run; resume needs the same
  std::vector<LoopStage> stages;
  int batch_size = 1;
  int validate_every = 0;     // 0: only at the end of each stage
  int checkpoint_every = 100;
  std::uint64_t seed = 0;
  bool has_validation = false;
  const DataParallelGroup* group = nullptr;  // the trainer's; required

  std::function<std::any(int stage, int iteration)> make_batch;  // the rank's shard; may run on a worker thread
  std::function<StepResult(std::any& batch, int stage, int iteration)> step;
  std::function<double()> validate;                           // larger is better
  std::function<void(const std::string& path)> save_model;
  std::function<void(torch::serialize::OutputArchive&)> save_state;  // network and optimizer
  std::function<void(torch::serialize::InputArchive&)> load_state;
};

// Sets save_state / load_state to the network's and the optimizer's state
// (the network kept channels-last after loading, as it trains).
void BindTrainingState(TrainingTask& task, torch::nn::Module& network, torch::optim::Optimizer& optimizer);

// Trains into `output_dir` (checkpoint.pt, best.agronav, last.agronav,
// train_log.csv, training_curve.png).
TrainSummary RunTrainingLoop(const TrainingTask& task, const std::string& output_dir, const TrainRun& run);

}  // namespace agronav

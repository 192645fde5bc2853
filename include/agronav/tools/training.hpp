// What every `agronav train ...` run shares: how a run is driven, and what
// it leaves behind.
#pragma once

#include <atomic>
#include <string>

namespace agronav {

// Data-parallel training over processes (libtorch's c10d with the Gloo
// backend): world_size processes, on one machine or several, each runs the
// same command with its rank; rank 0 listens at master_addr:master_port.
// Each rank makes its shard of every batch (the batch_size samples stay
// those of one process), the gradients are summed over the group, BatchNorm
// statistics span the group (synchronised), and only rank 0 writes the
// checkpoints, logs, curves and models. The batch size must divide by the
// world size. A resume may use another world size.
struct DataParallel {
  int world_size = 1;
  int rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double timeout_s = 1800;  // joining, or one collective, waiting longer fails (a rank gone or hung)
  // The group's BatchNorm (statistics and gradient sums in float64) also in
  // a world of one, so that one process reproduces a group's run to float
  // rounding (libtorch's float32 batch norm differs from it by up to 0.1%
  // of a gradient on small maps).
  bool synchronized_batch_norm = false;
};

// As torchrun sets them: WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT (each
// optional; world 1 without WORLD_SIZE). Throws ConfigError for a value that
// is not a number in range.
DataParallel DataParallelFromEnvironment();

struct TrainRun {
  bool resume = false;       // continue from <output_dir>/checkpoint.pt (same config only)
  int stop_after = -1;       // end this run after so many iterations (a checkpoint is kept); -1: train to the end
  // ... or once this many seconds of it have passed (checked after each
  // iteration; every process of a group stops at the same one); <= 0: no bound.
  double stop_after_seconds = 0;
  // Set (by Ctrl-C) to end the run after the iteration in progress, with a
  // checkpoint there: a --resume loses nothing. One decision for a group.
  const std::atomic<bool>* interrupt = nullptr;
  bool show_progress = true;
  DataParallel parallel;     // one process unless set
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
  bool interrupted = false;  // ended by TrainRun::interrupt (the checkpoint holds the last iteration)
};

}  // namespace agronav

#include "tools/train/training_loop.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/progress.hpp"
#include "nn/layers.hpp"
#include "nn/sharded_dropout.hpp"
#include "nn/synchronized_batch_norm.hpp"
#include "tools/train/training_log.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr int kLogEvery = 10;  // iterations per log row (mean loss over them)

struct State {
  int stage = 0;
  int iteration = 0;  // within the stage
  double best = -1;
  int best_iteration = 0;
};

// The checkpoint's archive: the fingerprint, where the run stands, the state.
torch::serialize::OutputArchive CheckpointArchive(const TrainingTask& task, const State& state) {
  torch::serialize::OutputArchive archive, model;
  task.save_state(model);
  archive.write("fingerprint", c10::IValue(task.fingerprint));
  archive.write("stage", c10::IValue(static_cast<int64_t>(state.stage)));
  archive.write("iteration", c10::IValue(static_cast<int64_t>(state.iteration)));
  archive.write("best_metric", c10::IValue(state.best));
  archive.write("best_iteration", c10::IValue(static_cast<int64_t>(state.best_iteration)));
  archive.write("state", model);
  return archive;
}

void SaveCheckpoint(const std::string& path, const TrainingTask& task, const State& state) {
  const std::string partial = path + ".partial";
  CheckpointArchive(task, state).save_to(partial);
  CommitPartial(partial, path);
}

// Where the run stands and the task's state from a checkpoint's bytes
// (`path` names it in the messages).
State LoadCheckpoint(const std::string& bytes, const std::string& path, const TrainingTask& task) {
  torch::serialize::InputArchive archive, model;
  c10::IValue value;
  State state;
  try {
    archive.load_from(bytes.data(), bytes.size());
    archive.read("fingerprint", value);
    if (value.toStringRef() != task.fingerprint)
      throw ConfigError(path + ": the checkpoint was made with another config; resume with the same config or start afresh");
    archive.read("stage", value);
    state.stage = static_cast<int>(value.toInt());
    archive.read("iteration", value);
    state.iteration = static_cast<int>(value.toInt());
    archive.read("best_metric", value);
    state.best = value.toDouble();
    archive.read("best_iteration", value);
    state.best_iteration = static_cast<int>(value.toInt());
    archive.read("state", model);
    task.load_state(model);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a readable checkpoint (corrupt or truncated)");
  }
  return state;
}

std::string ReadBytes(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": no checkpoint to resume from");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in) throw InputError(path + ": cannot be read");
  return bytes.str();
}

// The state every rank starts from: the checkpoint (read by rank 0 and sent
// to the others, so that they need no shared disk), or for a new
// data-parallel run rank 0's initial state.
State StartingState(const TrainingTask& task, const std::string& checkpoint, const TrainRun& run) {
  const DataParallelGroup& group = *task.group;
  if (run.resume) return LoadCheckpoint(group.Broadcast(group.leader() ? ReadBytes(checkpoint) : ""), checkpoint, task);
  State state;
  if (!group.distributed()) return state;
  std::ostringstream bytes;
  if (group.leader()) CheckpointArchive(task, state).save_to(bytes);
  LoadCheckpoint(group.Broadcast(bytes.str()), "rank 0's initial state", task);
  return state;
}
}  // namespace

void BindTrainingState(TrainingTask& task, torch::nn::Module& network, torch::optim::Optimizer& optimizer) {
  task.save_state = [&network, &optimizer](torch::serialize::OutputArchive& archive) {
    torch::serialize::OutputArchive net, opt;
    network.save(net);
    optimizer.save(opt);
    archive.write("network", net);
    archive.write("optimizer", opt);
  };
  task.load_state = [&network, &optimizer](torch::serialize::InputArchive& archive) {
    torch::serialize::InputArchive net, opt;
    archive.read("network", net);
    archive.read("optimizer", opt);
    network.load(net);
    optimizer.load(opt);
    // Loading may change the layout; keep NHWC so that numerics match an uninterrupted run.
    nn::ToChannelsLast(network);
  };
}

TrainSummary RunTrainingLoop(const TrainingTask& task, const std::string& output_dir, const TrainRun& run) {
  assert(task.group);
  const DataParallelGroup& group = *task.group;
  const bool leader = group.leader();
  if (leader) EnsureWritableDirectory(output_dir);
  const fs::path dir(output_dir);
  TrainSummary summary;
  summary.best_model = (dir / "best.agronav").string();
  summary.last_model = (dir / "last.agronav").string();
  summary.log = (dir / "train_log.csv").string();
  summary.curve = (dir / "training_curve.png").string();
  const std::string checkpoint = (dir / "checkpoint.pt").string();

  State state = StartingState(task, checkpoint, run);
  std::vector<TrainingLogRow> rows;
  if (run.resume && leader) rows = ReadTrainingLog(summary.log);
  // BatchNorm and dropout as one process would run them on the whole batch.
  std::optional<nn::BatchNormSynchronization> synchronized_norm;
  std::optional<nn::BatchShardScope> shard_rows;
  if (group.distributed() || run.parallel.synchronized_batch_norm)
    synchronized_norm.emplace([&group](torch::Tensor& t) { group.Sum(t); });
  if (group.distributed()) {
    const BatchShard shard = group.ShardOf(task.batch_size);
    shard_rows.emplace(nn::BatchShardRows{shard.first, shard.count, task.batch_size});
  }
  int done_before = 0;  // iterations of earlier stages
  for (int s = 0; s < state.stage; ++s) done_before += task.stages[s].iterations;
  const int global_start = done_before + state.iteration;
  rows.erase(std::remove_if(rows.begin(), rows.end(), [&](const TrainingLogRow& r) { return r.iteration > global_start; }),
             rows.end());
  int total_iterations = 0;
  for (const LoopStage& st : task.stages) total_iterations += st.iterations;

  const auto bar = MakeProgressBar(run.show_progress && leader, task.title, total_iterations, global_start);
  int run_iterations = 0;
  bool stopped = false;
  const auto started = std::chrono::steady_clock::now();
  long long images_seen = 0;
  double loss_sum = 0;
  int loss_count = 0;
  for (; state.stage < static_cast<int>(task.stages.size()); ++state.stage, state.iteration = 0) {
    const LoopStage& stage = task.stages[state.stage];
    // One batch ahead in a worker thread, so that decoding and augmenting
    // overlap the training step.
    std::future<std::any> next;
    if (state.iteration < stage.iterations)
      next = std::async(std::launch::async, task.make_batch, state.stage, state.iteration);
    while (state.iteration < stage.iterations && !stopped) {
      std::any batch = next.get();
      if (state.iteration + 1 < stage.iterations)
        next = std::async(std::launch::async, task.make_batch, state.stage, state.iteration + 1);
      const int global = done_before + state.iteration;
      torch::manual_seed(task.seed * 1000003ULL + static_cast<std::uint64_t>(global));  // dropout
      const StepResult step = task.step(batch, state.stage, state.iteration);
      if (step.trained) {
        loss_sum += step.loss;
        ++loss_count;
      }
      images_seen += task.batch_size;
      ++state.iteration;
      const int now = done_before + state.iteration;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      stopped = run.stop_after >= 0 && ++run_iterations >= run.stop_after;
      if (run.stop_after_seconds > 0 || run.interrupt) {
        // One decision for the group: a process that is out of time, or
        // interrupted, stops them all (and each knows which).
        const bool late = run.stop_after_seconds > 0 && seconds >= run.stop_after_seconds;
        const bool asked = run.interrupt && run.interrupt->load();
        torch::Tensor why = torch::tensor({late ? 1.0f : 0.0f, asked ? 1.0f : 0.0f});
        if (group.distributed()) group.Sum(why);
        summary.interrupted = why[1].item<float>() > 0;
        stopped = stopped || why[0].item<float>() > 0 || summary.interrupted;
      }
      summary.images_per_second = images_seen / std::max(seconds, 1e-9);

      const bool stage_end = state.iteration == stage.iterations;
      double metric = -1;
      if (leader && task.has_validation &&
          ((task.validate_every > 0 && now % task.validate_every == 0) || stage_end)) {
        metric = task.validate();
        if (metric > state.best) {
          state.best = metric;
          state.best_iteration = now;
          task.save_model(summary.best_model);
        }
      }
      if (now % kLogEvery == 0 || stage_end || metric >= 0) {
        rows.push_back({now, stage.name, loss_count ? loss_sum / loss_count : 0.0, step.lr, summary.images_per_second,
                        metric});
        loss_sum = 0;
        loss_count = 0;
      }
      if (leader && (now % task.checkpoint_every == 0 || stage_end || stopped)) {
        SaveCheckpoint(checkpoint, task, state);
        WriteTrainingLog(rows, task.metric, summary.log, summary.curve);
      }
      if (bar)
        bar->Update(now, fmt::format("{} loss {:.3f} lr {:.2g} {:.1f} img/s{}", stage.name, step.loss, step.lr,
                                     summary.images_per_second,
                                     state.best >= 0 ? fmt::format(" best {} {:.3f}", task.metric, state.best) : ""));
    }
    if (stopped) {
      // Let the batch prepared for the next iteration finish before leaving.
      if (next.valid()) next.wait();
      break;
    }
    done_before += stage.iterations;
  }
  if (bar) bar->Finish();
  if (leader) {
    task.save_model(summary.last_model);
    WriteTrainingLog(rows, task.metric, summary.log, summary.curve);
  }
  summary.iterations = done_before + (stopped ? state.iteration : 0);
  summary.best_metric = state.best;
  summary.best_iteration = state.best_iteration;
  if (!task.has_validation) summary.best_model.clear();
  return summary;
}

}  // namespace agronav

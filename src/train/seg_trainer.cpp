#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <future>
#include <mutex>

#include <fmt/format.h>

#include "../core/random.hpp"
#include "../seg/model_file.hpp"
#include "../seg/nn/layers.hpp"
#include "agronav/datasets.hpp"
#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/metrics.hpp"
#include "agronav/progress.hpp"
#include "agronav/seg_training.hpp"
#include "seg_augment.hpp"
#include "training_log.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr int kLogEvery = 10;  // iterations per log row (mean loss over them)

constexpr size_t kCacheBytesPerSource = size_t(2) << 30;

// Keeps decoded samples in memory (up to a budget): the training sets here
// are small, and decoding a 1.2 MP JPEG and its colour mask costs more than
// a training step on its crop. Safe to call from the loader thread.
class CachedSegDataset : public SegDataset {
 public:
  explicit CachedSegDataset(std::unique_ptr<SegDataset> inner) : inner_(std::move(inner)), cache_(inner_->size()) {}
  std::string name() const override { return inner_->name(); }
  ClassSet classes() const override { return inner_->classes(); }
  size_t size() const override { return inner_->size(); }
  SegSample Get(size_t index) const override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!cache_[index].image.empty()) return cache_[index];
    }
    SegSample sample = inner_->Get(index);
    std::lock_guard<std::mutex> lock(mutex_);
    const size_t bytes = sample.image.total() * sample.image.elemSize() + sample.labels.total();
    if (bytes_ + bytes <= kCacheBytesPerSource) {
      cache_[index] = sample;
      bytes_ += bytes;
    }
    return sample;
  }

 private:
  std::unique_ptr<SegDataset> inner_;
  mutable std::mutex mutex_;
  mutable std::vector<SegSample> cache_;
  mutable size_t bytes_ = 0;
};

struct Source {
  std::unique_ptr<SegDataset> data;
  double weight;
};

struct Batch {
  torch::Tensor images;  // float, normalized, [N, 3, H, W]
  torch::Tensor labels;  // int64 [N, H, W], 255 = ignore
};

// Labels from a data set's class set into the training one.
cv::Mat ToClassSet(const cv::Mat& labels, ClassSet from, ClassSet to) {
  if (from == to) return labels;
  return RemapLabels(labels, from == ClassSet::kAgroscapes ? AgroscapesToAdaptation() : AdaptationToAgroscapes());
}

std::uint64_t Mix(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  Random r(a ^ (b * 0x9E3779B97F4A7C15ULL) ^ (c * 0xC2B2AE3D27D4EB4FULL) ^ (d * 0x165667B19E3779F9ULL));
  return r.Next();
}

// Every batch is a pure function of (seed, stage, iteration): which data set,
// which image, and every augmentation draw.
Batch MakeBatch(const SegTrainConfig& config, const std::vector<Source>& sources, int stage, int iteration) {
  const int n = config.batch_size, h = config.crop_height, w = config.crop_width;
  torch::Tensor images = torch::empty({n, h, w, 3}, torch::kUInt8);
  torch::Tensor labels = torch::empty({n, h, w}, torch::kUInt8);
  double total_weight = 0;
  for (const Source& s : sources) total_weight += s.weight;
  AugmentOptions augment;
  augment.crop_height = h;
  augment.crop_width = w;
  augment.base_short_side = config.base_short_side;
  augment.scale_min = config.scale_min;
  augment.scale_max = config.scale_max;
  augment.cat_max_ratio = config.cat_max_ratio;
  augment.flip = config.flip;
  augment.photometric = config.photometric;
  for (int b = 0; b < n; ++b) {
    Random random(Mix(config.seed, stage, iteration, b));
    double pick = random.Uniform(0, total_weight);
    const Source* source = &sources.back();
    for (const Source& s : sources) {
      if (pick < s.weight) {
        source = &s;
        break;
      }
      pick -= s.weight;
    }
    const SegSample sample = source->data->Get(random.Next() % source->data->size());
    cv::Mat rgb, lab;
    Augment(sample.image, ToClassSet(sample.labels, source->data->classes(), config.classes), augment, random, rgb, lab);
    std::memcpy(images[b].data_ptr(), rgb.data, static_cast<size_t>(h) * w * 3);
    std::memcpy(labels[b].data_ptr(), lab.data, static_cast<size_t>(h) * w);
  }
  return {NormalizeForSegmentation(images.permute({0, 3, 1, 2})).contiguous(at::MemoryFormat::ChannelsLast),
          labels.to(torch::kLong)};
}

std::vector<Source> OpenSources(const SegTrainStage& stage) {
  std::vector<Source> sources;
  for (const SegTrainSource& s : stage.sources)
    sources.push_back({std::make_unique<CachedSegDataset>(OpenSegDataset(ParseDatasetSpec(s.dataset))), s.weight});
  return sources;
}

// mIoU over the validation sets, in the training class set.
double Validate(nn::SegNetwork& network, const SegTrainConfig& config,
                const std::vector<std::unique_ptr<SegDataset>>& sets) {
  ConfusionMatrix matrix(static_cast<int>(Classes(config.classes).size()));
  network.eval();
  for (const auto& set : sets) {
    for (size_t i = 0; i < set->size(); ++i) {
      const SegSample sample = set->Get(i);
      matrix.Add(SegmentWith(network, sample.image, config.validation_width, false),
                 ToClassSet(sample.labels, set->classes(), config.classes));
    }
  }
  network.train();
  return matrix.MeanIoU();
}

// Describes everything that shapes the run; a checkpoint resumes only with
// the same description.
std::string Fingerprint(const SegTrainConfig& c) {
  std::string s = fmt::format("{}|{}|{}|{}x{}|{}|{}-{}|{}|{}|{}|{}|{}|{}|{}|{}", c.architecture, ToString(c.classes),
                              c.batch_size, c.crop_height, c.crop_width, c.base_short_side, c.scale_min, c.scale_max,
                              c.cat_max_ratio, c.flip, c.photometric, c.momentum, c.weight_decay, c.poly_power,
                              c.min_lr, c.seed);
  for (const SegTrainStage& st : c.stages) {
    s += fmt::format("|{}:{}:{}", st.name, st.iterations, st.lr);
    for (const SegTrainSource& src : st.sources) s += fmt::format(":{}*{}", src.dataset, src.weight);
  }
  for (double w : c.class_weights) s += fmt::format("|w{}", w);
  return s;
}

struct State {
  int stage = 0;
  int iteration = 0;  // within the stage
  double best_miou = -1;
  int best_iteration = 0;
};

void SaveCheckpoint(const std::string& path, const std::string& fingerprint, const State& state,
                    nn::SegNetwork& network, torch::optim::SGD& optimizer) {
  torch::serialize::OutputArchive archive, model, opt;
  network.save(model);
  optimizer.save(opt);
  archive.write("fingerprint", c10::IValue(fingerprint));
  archive.write("stage", c10::IValue(static_cast<int64_t>(state.stage)));
  archive.write("iteration", c10::IValue(static_cast<int64_t>(state.iteration)));
  archive.write("best_miou", c10::IValue(state.best_miou));
  archive.write("best_iteration", c10::IValue(static_cast<int64_t>(state.best_iteration)));
  archive.write("model", model);
  archive.write("optimizer", opt);
  const std::string partial = path + ".partial";
  archive.save_to(partial);
  CommitPartial(partial, path);
}

State LoadCheckpoint(const std::string& path, const std::string& fingerprint, nn::SegNetwork& network,
                     torch::optim::SGD& optimizer) {
  if (!fs::exists(path)) throw InputError(path + ": no checkpoint to resume from");
  torch::serialize::InputArchive archive, model, opt;
  c10::IValue value;
  try {
    archive.load_from(path);
    archive.read("fingerprint", value);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a readable checkpoint (corrupt or truncated)");
  }
  if (value.toStringRef() != fingerprint)
    throw ConfigError(path + ": the checkpoint was made with another config; resume with the same config or start afresh");
  State state;
  archive.read("stage", value);
  state.stage = static_cast<int>(value.toInt());
  archive.read("iteration", value);
  state.iteration = static_cast<int>(value.toInt());
  archive.read("best_miou", value);
  state.best_miou = value.toDouble();
  archive.read("best_iteration", value);
  state.best_iteration = static_cast<int>(value.toInt());
  archive.read("model", model);
  archive.read("optimizer", opt);
  network.load(model);
  optimizer.load(opt);
  return state;
}

double PolyLr(double base, double min_lr, double power, int iteration, int total) {
  return (base - min_lr) * std::pow(1.0 - static_cast<double>(iteration) / total, power) + min_lr;
}

}  // namespace

SegTrainSummary TrainSegmentation(const SegTrainConfig& config, const SegTrainRun& run) {
  const bool resume = run.resume;
  config.Validate();
  EnsureWritableDirectory(config.output_dir);
  const fs::path dir(config.output_dir);
  SegTrainSummary summary;
  summary.best_model = (dir / "best.agronav").string();
  summary.last_model = (dir / "last.agronav").string();
  summary.log = (dir / "train_log.csv").string();
  summary.curve = (dir / "training_curve.png").string();
  const std::string checkpoint = (dir / "checkpoint.pt").string();
  const std::string fingerprint = Fingerprint(config);

  // Everything is opened first, so that a bad data set fails before training.
  std::vector<std::vector<Source>> stage_sources;
  for (const SegTrainStage& stage : config.stages) stage_sources.push_back(OpenSources(stage));
  std::vector<std::unique_ptr<SegDataset>> validation;
  for (const std::string& spec : config.validation) validation.push_back(OpenSegDataset(ParseDatasetSpec(spec)));

  const int num_classes = static_cast<int>(Classes(config.classes).size());
  torch::manual_seed(config.seed);
  SegModel model{{"", config.architecture, config.classes, num_classes, 0},
                 nn::MakeSegNetwork(config.architecture, num_classes)};
  nn::SegNetwork& network = *model.network;
  nn::ToChannelsLast(network);
  torch::optim::SGD optimizer(network.parameters(), torch::optim::SGDOptions(config.stages[0].lr)
                                                        .momentum(config.momentum)
                                                        .weight_decay(config.weight_decay));
  torch::Tensor class_weights;
  if (!config.class_weights.empty())
    class_weights = torch::tensor(std::vector<float>(config.class_weights.begin(), config.class_weights.end()));

  State state;
  std::vector<TrainingLogRow> rows;
  if (resume) {
    state = LoadCheckpoint(checkpoint, fingerprint, network, optimizer);
    // Loading may change the layout; keep NHWC so that numerics match an uninterrupted run.
    nn::ToChannelsLast(network);
    rows = ReadTrainingLog(summary.log);
  }
  int done_before = 0;  // iterations of earlier stages
  for (int s = 0; s < state.stage; ++s) done_before += config.stages[s].iterations;
  const int global_start = done_before + state.iteration;
  rows.erase(std::remove_if(rows.begin(), rows.end(), [&](const TrainingLogRow& r) { return r.iteration > global_start; }),
             rows.end());
  int total_iterations = 0;
  for (const SegTrainStage& st : config.stages) total_iterations += st.iterations;

  network.train();
  const auto bar = MakeProgressBar(run.show_progress, "train seg", total_iterations);
  int run_iterations = 0;
  bool stopped = false;
  const auto started = std::chrono::steady_clock::now();
  long long images_seen = 0;
  double loss_sum = 0;
  int loss_count = 0;
  for (; state.stage < static_cast<int>(config.stages.size()); ++state.stage, state.iteration = 0) {
    const SegTrainStage& stage = config.stages[state.stage];
    const std::vector<Source>& sources = stage_sources[state.stage];
    // One batch ahead in a worker thread, so that decoding and augmenting
    // overlap the training step.
    std::future<Batch> next;
    if (state.iteration < stage.iterations)
      next = std::async(std::launch::async, MakeBatch, std::cref(config), std::cref(sources), state.stage, state.iteration);
    while (state.iteration < stage.iterations && !stopped) {
      Batch batch = next.get();
      if (state.iteration + 1 < stage.iterations)
        next = std::async(std::launch::async, MakeBatch, std::cref(config), std::cref(sources), state.stage,
                          state.iteration + 1);
      const double lr = PolyLr(stage.lr, config.min_lr, config.poly_power, state.iteration, stage.iterations);
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::SGDOptions&>(group.options()).lr(lr);
      const int global = done_before + state.iteration;
      torch::manual_seed(config.seed * 1000003ULL + static_cast<std::uint64_t>(global));  // dropout
      double loss_value = 0;
      if ((batch.labels != 255).any().item<bool>()) {
        optimizer.zero_grad();
        const torch::Tensor logits = network.forward(batch.images);
        auto options = torch::nn::functional::CrossEntropyFuncOptions().ignore_index(255);
        if (class_weights.defined()) options.weight(class_weights);
        const torch::Tensor loss = torch::nn::functional::cross_entropy(logits, batch.labels, options);
        loss.backward();
        optimizer.step();
        loss_value = loss.item<double>();
        loss_sum += loss_value;
        ++loss_count;
      }
      images_seen += config.batch_size;
      ++state.iteration;
      stopped = run.stop_after >= 0 && ++run_iterations >= run.stop_after;
      const int now = done_before + state.iteration;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      summary.images_per_second = images_seen / std::max(seconds, 1e-9);

      const bool stage_end = state.iteration == stage.iterations;
      double miou = -1;
      if (!validation.empty() && (now % config.validate_every == 0 || stage_end)) {
        miou = Validate(network, config, validation);
        if (miou > state.best_miou) {
          state.best_miou = miou;
          state.best_iteration = now;
          SaveSegModel(model, summary.best_model);
        }
      }
      if (now % kLogEvery == 0 || stage_end || miou >= 0) {
        rows.push_back({now, stage.name, loss_count ? loss_sum / loss_count : 0.0, lr, summary.images_per_second, miou});
        loss_sum = 0;
        loss_count = 0;
      }
      if (now % config.checkpoint_every == 0 || stage_end || stopped) {
        SaveCheckpoint(checkpoint, fingerprint, state, network, optimizer);
        WriteTrainingLog(rows, "val_miou", summary.log, summary.curve);
      }
      if (bar)
        bar->Update(now, fmt::format("{} loss {:.3f} lr {:.4f} {:.1f} img/s{}", stage.name, loss_value, lr,
                                     summary.images_per_second,
                                     state.best_miou >= 0 ? fmt::format(" best mIoU {:.3f}", state.best_miou) : ""));
    }
    if (stopped) {
      // Let the batch prepared for the next iteration finish before leaving.
      if (next.valid()) next.wait();
      break;
    }
    done_before += stage.iterations;
  }
  if (bar) bar->Finish();
  SaveSegModel(model, summary.last_model);
  WriteTrainingLog(rows, "val_miou", summary.log, summary.curve);
  summary.iterations = done_before + (stopped ? state.iteration : 0);
  summary.best_miou = state.best_miou;
  summary.best_iteration = state.best_iteration;
  if (validation.empty()) summary.best_model.clear();
  return summary;
}

}  // namespace agronav

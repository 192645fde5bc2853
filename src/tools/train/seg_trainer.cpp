#include <algorithm>
#include <cstring>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/metrics.hpp"
#include "agronav/tools/seg_training.hpp"
#include "core/random.hpp"
#include "nn/layers.hpp"
#include "models/seg/model_file.hpp"
#include "tools/train/data_parallel.hpp"
#include "tools/train/seg_augment.hpp"
#include "tools/train/training_loop.hpp"

namespace agronav {
namespace {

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
// `shard`: the samples of the batch to make (a data-parallel rank's).
Batch MakeBatch(const SegTrainConfig& config, const std::vector<Source>& sources, int stage, int iteration,
                BatchShard shard) {
  const int n = shard.count, h = config.crop_height, w = config.crop_width;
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
    Random random(Mix(config.seed, stage, iteration, shard.first + b));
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

double PolyLr(double base, double min_lr, double power, int iteration, int total) {
  return (base - min_lr) * std::pow(1.0 - static_cast<double>(iteration) / total, power) + min_lr;
}

}  // namespace

TrainSummary TrainSegmentation(const SegTrainConfig& config, const TrainRun& run) {
  config.Validate();
  const DataParallelGroup group(run.parallel);
  const BatchShard shard = group.ShardOf(config.batch_size);
  // Everything is opened first, so that a bad data set fails before training.
  std::vector<std::vector<Source>> stage_sources;
  for (const SegTrainStage& stage : config.stages) stage_sources.push_back(OpenSources(stage));
  std::vector<std::unique_ptr<SegDataset>> validation;
  for (const std::string& spec : config.validation) validation.push_back(OpenSegDataset(ParseDatasetSpec(spec)));

  const int num_classes = static_cast<int>(Classes(config.classes).size());
  torch::manual_seed(config.seed);
  SegModel model = NewSegModel(config.architecture, config.classes, num_classes);
  nn::SegNetwork& network = *model.network;
  nn::ToChannelsLast(network);
  torch::optim::SGD optimizer(network.parameters(), torch::optim::SGDOptions(config.stages[0].lr)
                                                        .momentum(config.momentum)
                                                        .weight_decay(config.weight_decay));
  torch::Tensor class_weights;
  if (!config.class_weights.empty())
    class_weights = torch::tensor(std::vector<float>(config.class_weights.begin(), config.class_weights.end()));

  TrainingTask task;
  task.title = "train seg";
  task.metric = "val_miou";
  task.fingerprint = Fingerprint(config);
  for (const SegTrainStage& stage : config.stages) task.stages.push_back({stage.name, stage.iterations});
  task.batch_size = config.batch_size;
  task.validate_every = config.validate_every;
  task.checkpoint_every = config.checkpoint_every;
  task.seed = config.seed;
  task.has_validation = !validation.empty();
  task.group = &group;
  task.make_batch = [&](int stage, int iteration) -> std::any {
    return MakeBatch(config, stage_sources[stage], stage, iteration, shard);
  };
  task.step = [&](std::any& any_batch, int stage, int iteration) {
    const Batch& batch = std::any_cast<Batch&>(any_batch);
    const SegTrainStage& st = config.stages[stage];
    StepResult result;
    result.lr = PolyLr(st.lr, config.min_lr, config.poly_power, iteration, st.iterations);
    for (auto& param_group : optimizer.param_groups()) static_cast<torch::optim::SGDOptions&>(param_group.options()).lr(result.lr);
    if (group.Sum((batch.labels != 255).sum().item<double>()) == 0) return result;  // nothing labelled
    optimizer.zero_grad();
    // The cross-entropy of the logits, plus the auxiliary head's times its
    // weight where the network has one, over the group's batch.
    const nn::SegNetwork::TrainingOutputs out = network.ForwardForTraining(batch.images);
    std::vector<LossTerm> terms{CrossEntropyTerm(out.logits, batch.labels, class_weights, 255)};
    if (out.auxiliary.defined())
      terms.push_back(CrossEntropyTerm(out.auxiliary, batch.labels, class_weights, 255, network.AuxiliaryLossWeight()));
    const torch::Tensor loss = group.Loss(terms);
    loss.backward();
    group.SumGradients(network.parameters());
    optimizer.step();
    result.trained = true;
    result.loss = group.Sum(loss.item<double>());
    return result;
  };
  task.validate = [&] { return Validate(network, config, validation); };
  task.save_model = [&](const std::string& path) { SaveSegModel(model, path); };
  BindTrainingState(task, network, optimizer);
  network.train();
  return RunTrainingLoop(task, config.output_dir, run);
}

}  // namespace agronav

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "agronav/classical.hpp"
#include "agronav/error.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/progress.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/fused_training.hpp"
#include "agronav/tools/metrics.hpp"
#include "core/random.hpp"
#include "nn/kernels/argmax_of_resized.hpp"
#include "nn/layers.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/lines/line_model_file.hpp"
#include "tools/train/data_parallel.hpp"
#include "tools/train/fused_augment.hpp"
#include "tools/train/training_loop.hpp"
#include "tools/train/weight_average.hpp"

namespace agronav {
namespace {

namespace F = torch::nn::functional;

const int kKinds = static_cast<int>(FusedLineKindNames().size());

struct SourceSet {
  std::string name;
  double weight = 1;
  std::vector<FusedSample> samples;  // longer sides at most max_side
};

cv::Mat ToAdaptation(const cv::Mat& labels, ClassSet from) {
  return from == ClassSet::kAdaptation ? labels : RemapLabels(labels, AgroscapesToAdaptation());
}

// Brings a sample's image, labels and lines to a longer side of at most max_side.
void Shrink(FusedSample& s, int max_side) {
  const int longer = std::max(s.image.cols, s.image.rows);
  if (longer <= max_side) return;
  const double f = double(max_side) / longer;
  const ImageSize from{s.image.cols, s.image.rows};
  const ImageSize to{std::max(1, int(std::lround(from.width * f))), std::max(1, int(std::lround(from.height * f)))};
  cv::resize(s.image, s.image, cv::Size(to.width, to.height), 0, 0, cv::INTER_AREA);
  if (!s.labels.empty()) cv::resize(s.labels, s.labels, cv::Size(to.width, to.height), 0, 0, cv::INTER_NEAREST);
  for (auto* lines : {&s.lines, &s.unsure})
    for (auto& kind : *lines)
      for (Line& l : kind) l = ScaleLine(l, from, to);
}

FusedSample FromLineSample(const LineSample& ls, const std::string& kind) {
  FusedSample s;
  s.image = ls.image;
  s.labels = ls.labels;
  s.has_lines.assign(kKinds, false);
  s.lines.assign(kKinds, {});
  const int k = FusedLineKindIndex(kind);
  s.has_lines[k] = true;
  s.lines[k] = ls.lines;
  return s;
}

std::unique_ptr<LineDataset> OpenLines(const DatasetSpec& spec, const std::string& kind) {
  DatasetSpec s = spec;
  s.kind = kind;
  return OpenLineDataset(s);
}

// Decodes every sample once (the sets are small; decoding costs more than a
// step on it). synth:DIR gives classes, rows and boundaries of each frame.
SourceSet PrepareSource(const FusedTrainSource& source, int max_side, bool show_progress) {
  const DatasetSpec spec = ParseDatasetSpec(source.dataset);
  SourceSet set;
  set.name = source.dataset;
  set.weight = source.weight;
  auto add = [&](size_t count, const std::function<FusedSample(size_t)>& get) {
    const auto bar = MakeProgressBar(show_progress, "prepare " + source.dataset, static_cast<long long>(count));
    for (size_t i = 0; i < count; ++i) {
      FusedSample s = get(i);
      Shrink(s, max_side);
      set.samples.push_back(std::move(s));
      if (bar) bar->Update(static_cast<long long>(i + 1));
    }
    if (bar) bar->Finish();
  };
  if (spec.kind == "synth") {
    const auto boundaries = OpenLines(spec, "synth");
    const auto rows = OpenLines(spec, "synth-rows");
    if (rows->size() != boundaries->size())
      throw InputError(spec.path + ": rows/ and boundaries/ list different frames");
    add(boundaries->size(), [&](size_t i) {
      FusedSample s = FromLineSample(boundaries->Get(i), "boundary");
      const LineSample r = rows->Get(i);
      s.has_lines[FusedLineKindIndex("row")] = true;
      s.lines[FusedLineKindIndex("row")] = r.lines;
      return s;
    });
  } else if (spec.kind == "crdld" || spec.kind == "synth-rows" || spec.kind == "pseudo-rows") {
    const auto data = OpenLineDataset(spec);
    add(data->size(), [&](size_t i) {
      const LineSample ls = data->Get(i);
      FusedSample s = FromLineSample(ls, data->line_kind());
      if (!ls.unsure_lines.empty()) {
        s.unsure.assign(kKinds, {});
        s.unsure[FusedLineKindIndex(data->line_kind())] = ls.unsure_lines;
      }
      if (source.pseudo_labels == "excess-green" && s.labels.empty()) s.labels = SegmentExcessGreen(s.image, {});
      return s;
    });
  } else if (spec.kind == "nkl" || spec.kind == "sel") {
    throw ConfigError(source.dataset + ": semantic line sets have neither rows nor crop boundaries (the fused "
                      "network's line kinds); use crdld, synth or a segmentation set");
  } else {
    const auto data = OpenSegDataset(spec);
    add(data->size(), [&](size_t i) {
      const SegSample ss = data->Get(i);
      FusedSample s;
      s.image = ss.image;
      s.labels = ToAdaptation(ss.labels, data->classes());
      s.has_lines.assign(kKinds, false);
      s.lines.assign(kKinds, {});
      return s;
    });
  }
  if (set.samples.empty()) throw InputError(source.dataset + ": no samples");
  return set;
}

struct Batch {
  torch::Tensor images;     // normalized RGB [N, 3, H, W], channels-last
  torch::Tensor labels;     // int64 [N, H, W], 255 ignore
  torch::Tensor targets;    // [N, kinds, numangle, numrho]
  torch::Tensor line_mask;  // [N, kinds]: 1 where the sample supervises that kind
  // [N, kinds, numangle, numrho]: 0 at the bins of a sample's unsure lines
  // (where no true line's are), else 1; undefined where no sample has any.
  torch::Tensor bin_weight;
};

const SourceSet& PickSource(const std::vector<SourceSet>& sets, Random& random) {
  double total = 0;
  for (const SourceSet& s : sets) total += s.weight;
  double pick = random.Uniform(0, total);
  for (const SourceSet& s : sets) {
    if (pick < s.weight) return s;
    pick -= s.weight;
  }
  return sets.back();
}

// Every batch is a pure function of (seed, iteration); `shard`: the samples
// of it to make (a data-parallel rank's).
Batch MakeBatch(const FusedTrainConfig& c, const std::vector<SourceSet>& sets, int iteration, BatchShard shard) {
  const int n = shard.count, h = c.input.height, w = c.input.width;
  const HoughGrid grid{c.input, c.numangle, c.numrho};
  torch::Tensor images = torch::empty({n, h, w, 3}, torch::kUInt8);
  torch::Tensor labels = torch::empty({n, h, w}, torch::kUInt8);
  Batch batch;
  batch.targets = torch::zeros({n, kKinds, c.numangle, c.numrho});
  batch.line_mask = torch::zeros({n, kKinds});
  for (int b = 0; b < n; ++b) {
    Random random(
        BatchItemSeed(c.seed, static_cast<std::uint64_t>(iteration), static_cast<std::uint64_t>(shard.first + b)));
    const SourceSet& set = PickSource(sets, random);
    const FusedSample& sample = set.samples[random.Next() % set.samples.size()];
    const AugmentedSample a = Augment(sample, c, random);
    std::memcpy(images[b].data_ptr(), a.rgb.data, static_cast<size_t>(h) * w * 3);
    std::memcpy(labels[b].data_ptr(), a.labels.data, static_cast<size_t>(h) * w);
    for (int k = 0; k < kKinds; ++k) {
      if (!sample.has_lines[k]) continue;
      batch.line_mask[b][k] = 1.0f;
      const cv::Mat target = HoughLabelMap(LinesToGridImage(a.lines[k], c.input, grid), grid);
      std::memcpy(batch.targets[b][k].data_ptr(), target.ptr<float>(), sizeof(float) * c.numangle * c.numrho);
      if (a.unsure.empty() || a.unsure[k].empty()) continue;
      if (!batch.bin_weight.defined()) batch.bin_weight = torch::ones({n, kKinds, c.numangle, c.numrho});
      const cv::Mat unsure = HoughLabelMap(LinesToGridImage(a.unsure[k], c.input, grid), grid);
      const cv::Mat ignored = (unsure > 0) & (target <= 0);
      cv::Mat weight(ignored.size(), CV_32F, cv::Scalar(1));
      weight.setTo(0, ignored);
      std::memcpy(batch.bin_weight[b][k].data_ptr(), weight.ptr<float>(), sizeof(float) * c.numangle * c.numrho);
    }
  }
  batch.images = nn::NormalizeForLines(images.permute({0, 3, 1, 2})).contiguous(at::MemoryFormat::ChannelsLast);
  batch.labels = labels.to(torch::kLong);
  return batch;
}

// The cross-entropy's weight of each adaptation class (1 unless the config
// names it); nothing when all weigh 1.
std::optional<torch::Tensor> ClassWeightTensor(const FusedTrainConfig& c) {
  if (c.class_weights.empty()) return std::nullopt;
  const auto& classes = Classes(ClassSet::kAdaptation);
  torch::Tensor weights = torch::ones({static_cast<int64_t>(classes.size())});
  for (size_t i = 0; i < classes.size(); ++i)
    if (const auto it = c.class_weights.find(classes[i].name); it != c.class_weights.end())
      weights[static_cast<int64_t>(i)] = it->second;
  return weights;
}

// The loss of a batch: class cross-entropy over labelled pixels plus the
// weighted Hough BCE (the mean over the bins of each supervised map), each
// over the group's batch.
std::vector<LossTerm> FusedLossTerms(nn::FusedNetworkImpl& network, const Batch& batch, double line_loss_weight,
                                     const std::optional<torch::Tensor>& class_weights) {
  const nn::FusedOutputs out = network.forward(batch.images);
  const torch::Tensor logits = nn::Resize(out.seg_logits, {batch.images.size(2), batch.images.size(3)});
  torch::Tensor per_bin = F::binary_cross_entropy_with_logits(
      out.hough_logits, batch.targets, F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kNone));
  if (batch.bin_weight.defined()) per_bin = per_bin * batch.bin_weight;
  const torch::Tensor bce = per_bin.mean({2, 3});
  return {CrossEntropyTerm(logits, batch.labels, class_weights.value_or(torch::Tensor()), kIgnoreLabel),
          {(bce * batch.line_mask).sum(), batch.line_mask.sum().item<double>(), line_loss_weight}};
}

// Held-out sets, prepared once at the network's input size.
struct LineValidation {
  std::string name;
  int kind = 0;
  std::vector<cv::Mat> inputs;            // BGR at the input size
  std::vector<std::vector<Line>> lines;   // in the input frame
};
struct SegValidation {
  std::string name;
  std::vector<cv::Mat> images;  // BGR, longer side at most max_side
  std::vector<cv::Mat> labels;  // adaptation classes, 255 ignore
};

LineValidation PrepareLineValidation(const std::string& spec_text, const FusedTrainConfig& c) {
  const auto data = OpenLineDataset(ParseDatasetSpec(spec_text));
  LineValidation v;
  v.name = spec_text;
  v.kind = FusedLineKindIndex(data->line_kind());
  const HoughGrid grid{c.input, c.numangle, c.numrho};
  for (size_t i = 0; i < data->size(); ++i) {
    const LineSample s = data->Get(i);
    v.inputs.push_back(ResizeForLines(s.image, c.input));
    v.lines.push_back(LinesToGridImage(s.lines, {s.image.cols, s.image.rows}, grid));
  }
  return v;
}

SegValidation PrepareSegValidation(const std::string& spec_text, const FusedTrainConfig& c) {
  const auto data = OpenSegDataset(ParseDatasetSpec(spec_text));
  SegValidation v;
  v.name = spec_text;
  for (size_t i = 0; i < data->size(); ++i) {
    const SegSample ss = data->Get(i);
    FusedSample s;
    s.image = ss.image;
    s.labels = ToAdaptation(ss.labels, data->classes());
    Shrink(s, c.max_side);
    v.images.push_back(s.image);
    v.labels.push_back(s.labels);
  }
  return v;
}

double ScoreLines(nn::FusedNetworkImpl& network, const FusedTrainConfig& c, const LineValidation& v) {
  const HoughGrid grid{c.input, c.numangle, c.numrho};
  HoughDecodeOptions decode;
  decode.threshold = c.threshold;
  LineCounts counts;
  constexpr size_t kChunk = 8;
  for (size_t start = 0; start < v.inputs.size(); start += kChunk) {
    const size_t end = std::min(v.inputs.size(), start + kChunk);
    const std::vector<cv::Mat> chunk(v.inputs.begin() + start, v.inputs.begin() + end);
    const torch::Tensor probability = torch::sigmoid(network.forward(LineBatch(chunk, true)).hough_logits);
    for (size_t i = start; i < end; ++i) {
      const torch::Tensor map = probability[static_cast<int64_t>(i - start)][v.kind].contiguous();
      const cv::Mat m(c.numangle, c.numrho, CV_32F, map.data_ptr<float>());
      std::vector<Line> predicted;
      for (const ScoredLine& l : LinesFromHoughMap(m, grid, decode, c.input)) predicted.push_back(l.line);
      counts.Merge(CountLineMatches(predicted, v.lines[i], c.input));
    }
  }
  return LineMetricsFrom(counts).mean_f;
}

// The adaptation-class confusion of the network's labels over a set.
ConfusionMatrix Confusion(nn::FusedNetworkImpl& network, const FusedTrainConfig& c, const SegValidation& v) {
  ConfusionMatrix matrix(adaptation::kCount);
  for (size_t i = 0; i < v.images.size(); ++i) {
    const cv::Mat& image = v.images[i];
    const nn::FusedOutputs out = network.forward(LineBatch({ResizeForLines(image, c.input)}, true));
    const torch::Tensor labels =
        nn::ArgmaxOfResized(out.seg_logits.to(torch::kFloat), {{c.input.height, c.input.width}, {image.rows, image.cols}})[0]
            .contiguous();
    matrix.Add(cv::Mat(image.rows, image.cols, CV_8UC1, labels.data_ptr<std::uint8_t>()), v.labels[i]);
  }
  return matrix;
}

// Vegetation against everything else (the IoU of a two-class confusion).
double ScoreVegetation(nn::FusedNetworkImpl& network, const FusedTrainConfig& c, const SegValidation& v) {
  const ConfusionMatrix m = Confusion(network, c, v);
  const int veg = adaptation::kVegetation;
  long long hit = m.count(veg, veg), claimed = 0, labelled = 0;
  for (int k = 0; k < m.num_classes(); ++k) {
    claimed += m.count(k, veg);
    labelled += m.count(veg, k);
  }
  const long long union_ = claimed + labelled - hit;
  return union_ > 0 ? double(hit) / double(union_) : std::nan("");
}

// Mean IoU of human and vehicle; a class the set never shows nor the network
// predicts counts as 1 (nothing to find, nothing claimed).
double ScoreHazards(nn::FusedNetworkImpl& network, const FusedTrainConfig& c, const SegValidation& v) {
  const std::vector<double> iou = Confusion(network, c, v).IoU();
  auto score = [](double x) { return std::isnan(x) ? 1.0 : x; };
  return 0.5 * (score(iou[adaptation::kHuman]) + score(iou[adaptation::kVehicle]));
}

// Each kind's share of parameter space that is a line, over the sources'
// unaugmented samples (a bounded number of them).
std::vector<double> MeanTargets(const std::vector<SourceSet>& sets, const FusedTrainConfig& c) {
  const HoughGrid grid{c.input, c.numangle, c.numrho};
  std::vector<double> sum(kKinds, 0);
  std::vector<int> count(kKinds, 0);
  for (const SourceSet& set : sets)
    for (size_t i = 0; i < set.samples.size(); i += std::max<size_t>(1, set.samples.size() / 200)) {
      const FusedSample& s = set.samples[i];
      for (int k = 0; k < kKinds; ++k) {
        if (!s.has_lines[k]) continue;
        sum[k] += cv::mean(HoughLabelMap(LinesToGridImage(s.lines[k], {s.image.cols, s.image.rows}, grid), grid))[0];
        ++count[k];
      }
    }
  std::vector<double> mean(kKinds, 0.005);  // a kind no source has keeps a small prior
  for (int k = 0; k < kKinds; ++k)
    if (count[k] > 0 && sum[k] > 0) mean[k] = std::clamp(sum[k] / count[k], 1e-5, 0.5);
  return mean;
}

double LearningRate(const FusedTrainConfig& c, int iteration) {
  if (iteration < c.warmup) return c.lr * (iteration + 1) / c.warmup;
  const double progress = double(iteration - c.warmup) / std::max(1, c.iterations - c.warmup);
  return (c.lr - c.min_lr) * std::pow(std::max(0.0, 1.0 - progress), c.poly_power) + c.min_lr;
}

std::string Fingerprint(const FusedTrainConfig& c) {
  std::string s = fmt::format(
      "fused|{}|{}x{}|{}x{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", c.architecture, c.numangle,
      c.numrho, c.input.width, c.input.height, c.default_line_kind, c.iterations, c.batch_size, c.lr, c.weight_decay,
      c.warmup, c.poly_power, c.min_lr, c.line_loss_weight, c.crop_probability, c.crop_min_scale, c.flip,
      c.photometric, c.low_resolution_probability, c.blur_probability, c.jpeg_probability, c.max_side, c.seed,
      c.threshold);
  if (c.weight_average > 0) s += fmt::format("|average {}", c.weight_average);
  if (!c.init_from.empty()) s += "|init " + c.init_from;
  for (const auto& [name, weight] : c.class_weights) s += fmt::format("|class {}*{}", name, weight);
  for (const FusedTrainSource& source : c.sources)
    s += fmt::format("|{}*{}", source.dataset, source.weight) +
         (source.pseudo_labels.empty() ? "" : "+" + source.pseudo_labels);
  return s;
}

// A further stage starts where an earlier model ended.
void StartFrom(const std::string& path, FusedModelFile& model) {
  const FusedModelFile start = LoadFusedModel(path);
  const FusedModelInfo &have = start.info, &want = model.info;
  if (!nn::CanStartFrom(want.architecture, have.architecture) || have.num_classes != want.num_classes ||
      have.numangle != want.numangle || have.numrho != want.numrho)
    throw ConfigError(fmt::format(
        "init_from {}: a {} with {} classes and {}x{} Hough bins, but the config asks for a {} with {} classes and "
        "{}x{}",
        path, have.architecture, have.num_classes, have.numangle, have.numrho, want.architecture, want.num_classes,
        want.numangle, want.numrho));
  nn::CopyWeightsInto(*start.network, *model.network);
}

}  // namespace

TrainSummary TrainFused(const FusedTrainConfig& config, const TrainRun& run) {
  config.Validate();
  const DataParallelGroup group(run.parallel);
  const BatchShard shard = group.ShardOf(config.batch_size);
  const bool leader = group.leader();
  torch::manual_seed(static_cast<uint64_t>(config.seed));
  FusedModelInfo info;
  info.architecture = config.architecture;
  info.numangle = config.numangle;
  info.numrho = config.numrho;
  info.input = config.input;
  info.default_line_kind = config.default_line_kind;
  FusedModelFile model = MakeFusedModel(info);  // a wrong architecture fails here, before the data is read
  if (!config.init_from.empty()) StartFrom(config.init_from, model);  // and so does a wrong start

  // Everything is read first, so that bad data fails before training (the
  // held-out sets by rank 0, which alone validates).
  std::vector<SourceSet> sources;
  for (const FusedTrainSource& s : config.sources)
    sources.push_back(PrepareSource(s, config.max_side, run.show_progress && leader));
  std::vector<LineValidation> line_validation;
  std::vector<SegValidation> seg_validation, hazard_validation;
  if (leader) {
    for (const std::string& s : config.validation_lines) line_validation.push_back(PrepareLineValidation(s, config));
    for (const std::string& s : config.validation_seg) seg_validation.push_back(PrepareSegValidation(s, config));
    for (const std::string& s : config.validation_hazards) hazard_validation.push_back(PrepareSegValidation(s, config));
  }

  nn::FusedNetworkImpl& network = *model.network;
  const std::optional<torch::Tensor> class_weights = ClassWeightTensor(config);
  if (config.init_from.empty()) network.line_head()->SetOutputPrior(MeanTargets(sources, config));
  nn::ToChannelsLast(network);
  torch::optim::AdamW optimizer(network.parameters(),
                                torch::optim::AdamWOptions(config.lr).weight_decay(config.weight_decay));
  // What is validated and saved: the network itself, or its weight average.
  FusedModelFile averaged = model;
  std::optional<WeightAverage> average;
  if (config.weight_average > 0) {
    averaged = MakeFusedModel(info);
    nn::ToChannelsLast(*averaged.network);
    average.emplace(network, *averaged.network, config.weight_average);
  }

  if (leader) std::filesystem::create_directories(config.output_dir);
  const std::string validation_csv = config.output_dir + "/validation.csv";
  int last_iteration = 0;

  TrainingTask task;
  task.title = "train fused";
  task.metric = "val_score";
  task.fingerprint = Fingerprint(config);
  task.stages = {{"train", config.iterations}};
  task.batch_size = config.batch_size;
  task.validate_every = config.validate_every;
  task.checkpoint_every = config.checkpoint_every;
  task.seed = config.seed;
  task.has_validation = true;
  task.group = &group;
  task.make_batch = [&](int, int iteration) -> std::any { return MakeBatch(config, sources, iteration, shard); };
  task.step = [&](std::any& any_batch, int, int iteration) {
    const Batch& batch = std::any_cast<Batch&>(any_batch);
    const double lr = LearningRate(config, iteration);
    for (auto& param_group : optimizer.param_groups())
      static_cast<torch::optim::AdamWOptions&>(param_group.options()).lr(lr);
    optimizer.zero_grad();
    const torch::Tensor loss = group.Loss(FusedLossTerms(network, batch, config.line_loss_weight, class_weights));
    if (!loss.defined()) return StepResult{false, 0, lr};  // nothing supervised in the group's batch
    loss.backward();
    group.SumGradients(network.parameters());
    optimizer.step();
    if (average) average->Update(iteration);
    last_iteration = iteration + 1;
    return StepResult{true, group.Sum(loss.item<double>()), lr};
  };
  task.validate = [&] {
    nn::FusedNetworkImpl& validated = *averaged.network;
    validated.eval();
    torch::NoGradGuard no_grad;
    std::vector<std::pair<std::string, double>> scores;
    for (const LineValidation& v : line_validation) scores.emplace_back(v.name, ScoreLines(validated, config, v));
    for (const SegValidation& v : seg_validation) scores.emplace_back(v.name, ScoreVegetation(validated, config, v));
    for (const SegValidation& v : hazard_validation)
      scores.emplace_back("hazards " + v.name, ScoreHazards(validated, config, v));
    network.train();
    const bool header = !std::filesystem::exists(validation_csv);
    std::ofstream csv(validation_csv, std::ios::app);
    if (header) csv << "iteration,set,score\n";
    double sum = 0;
    for (const auto& [name, score] : scores) {
      csv << last_iteration << ',' << name << ',' << fmt::format("{:.4f}", score) << '\n';
      sum += score;
    }
    return sum / static_cast<double>(scores.size());
  };
  task.save_model = [&](const std::string& path) { SaveFusedModel(averaged, path); };
  BindTrainingState(task, network, optimizer);
  if (average) {
    // The average is part of the state: an exact resume needs it.
    task.save_state = [&, save = task.save_state](torch::serialize::OutputArchive& archive) {
      save(archive);
      torch::serialize::OutputArchive state;
      averaged.network->save(state);
      archive.write("weight_average", state);
    };
    task.load_state = [&, load = task.load_state](torch::serialize::InputArchive& archive) {
      load(archive);
      torch::serialize::InputArchive state;
      archive.read("weight_average", state);
      averaged.network->load(state);
      nn::ToChannelsLast(*averaged.network);
    };
  }
  network.train();
  return RunTrainingLoop(task, config.output_dir, run);
}

}  // namespace agronav

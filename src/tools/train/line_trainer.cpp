#include <algorithm>
#include <cstring>
#include <functional>

#include <fmt/format.h>

#include "agronav/error.hpp"
#include "agronav/hough_space.hpp"
#include "agronav/overlay.hpp"
#include "agronav/pipeline.hpp"
#include "agronav/progress.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/line_training.hpp"
#include "agronav/tools/metrics.hpp"
#include "core/random.hpp"
#include "nn/layers.hpp"
#include "models/lines/line_model_file.hpp"
#include "tools/train/data_parallel.hpp"
#include "tools/train/training_loop.hpp"

namespace agronav {
namespace {

// A sample as the network sees it: the input (raw or overlay) at the input
// size, its lines in that frame, and the targets of it and of its mirror.
struct PreparedSample {
  cv::Mat input;  // BGR at the network's input size
  std::vector<Line> lines;
  cv::Mat target, flipped_target;  // CV_32F numangle x numrho
};

struct PreparedSet {
  std::string line_kind;
  std::vector<PreparedSample> samples;
};

// The network's input of a sample at the sample's size: the frame, or its
// overlay with a segmenter's mask or with the data set's own class mask.
using InputMaker = std::function<cv::Mat(const LineSample& sample, const LineDataset& data)>;

InputMaker MakeInputMaker(const LineTrainConfig& config, std::unique_ptr<Pipeline>& segmenter) {
  if (config.input_kind == "raw") return [](const LineSample& s, const LineDataset&) { return s.image; };
  if (config.overlay_method == "labels")
    return [](const LineSample& s, const LineDataset& data) {
      if (s.labels.empty())
        throw InputError(data.name() + ": overlay.method labels needs class masks, and this data set has none "
                         "(synthetic sets have them; use classical or learned)");
      return OverlayLabels(s.image, s.labels, ClassSet::kAdaptation);
    };
  PipelineOptions options;
  options.method = ParseMethod(config.overlay_method);
  options.seg_model = config.overlay_seg_model;
  segmenter = std::make_unique<Pipeline>(options);
  const Pipeline* pipeline = segmenter.get();
  return [pipeline](const LineSample& s, const LineDataset&) { return pipeline->OverlayOf(s.image); };
}

// Decodes, overlays and resizes every image once: the sets are small, and a
// training step costs less than preparing its inputs again.
PreparedSet Prepare(const std::vector<std::string>& specs, const LineTrainConfig& config, const InputMaker& make_input,
                    bool show_progress) {
  const HoughGrid grid{config.input, config.numangle, config.numrho};
  PreparedSet set;
  for (const std::string& spec : specs) {
    const std::unique_ptr<LineDataset> data = OpenLineDataset(ParseDatasetSpec(spec));
    if (set.line_kind.empty()) set.line_kind = data->line_kind();
    const auto bar = MakeProgressBar(show_progress, "prepare " + data->name(), static_cast<long long>(data->size()));
    for (size_t i = 0; i < data->size(); ++i) {
      const LineSample sample = data->Get(i);
      PreparedSample p;
      p.input = ResizeForLines(make_input(sample, *data), config.input);
      p.lines = LinesToGridImage(sample.lines, {sample.image.cols, sample.image.rows}, grid);
      p.target = HoughLabelMap(p.lines, grid);
      std::vector<Line> mirrored;
      for (const Line& l : p.lines) mirrored.push_back(FlipHorizontally(l, config.input.width));
      p.flipped_target = HoughLabelMap(mirrored, grid);
      set.samples.push_back(std::move(p));
      if (bar) bar->Update(static_cast<long long>(i + 1));
    }
    if (bar) bar->Finish();
  }
  if (set.samples.empty()) throw InputError("the line training data (" + specs.front() + ") has no samples");
  return set;
}

struct Batch {
  torch::Tensor images;   // normalized [N, 3, H, W]
  torch::Tensor targets;  // [N, 1, numangle, numrho]
};

// Every batch is a pure function of (seed, iteration); `shard`: the samples
// of it to make (a data-parallel rank's).
Batch MakeBatch(const LineTrainConfig& config, const PreparedSet& set, int iteration, BatchShard shard) {
  std::vector<cv::Mat> images;
  torch::Tensor targets = torch::empty({shard.count, 1, config.numangle, config.numrho});
  for (int b = 0; b < shard.count; ++b) {
    Random random(BatchItemSeed(config.seed, static_cast<std::uint64_t>(iteration),
                                static_cast<std::uint64_t>(shard.first + b)));
    const PreparedSample& s = set.samples[random.Next() % set.samples.size()];
    const bool flip = config.flip && (random.Next() & 1);
    cv::Mat image;  // flipped into a new buffer: the prepared input must stay as it is
    if (flip)
      cv::flip(s.input, image, 1);
    else
      image = s.input;
    images.push_back(image);
    const cv::Mat& target = flip ? s.flipped_target : s.target;
    std::memcpy(targets[b].data_ptr(), target.ptr<float>(), sizeof(float) * config.numangle * config.numrho);
  }
  return {LineBatch(images, /*channels_last=*/true), targets};
}

// Mean F over the EA thresholds (and the rest) on prepared validation data,
// scored in the input frame as the DHT protocol does at 400x400.
LineMetrics Evaluate(nn::LineNetworkImpl& network, const LineTrainConfig& config, const PreparedSet& set) {
  const HoughGrid grid{config.input, config.numangle, config.numrho};
  HoughDecodeOptions decode;
  decode.threshold = config.threshold;
  LineCounts counts;
  network.eval();
  {
    torch::NoGradGuard no_grad;
    constexpr size_t kChunk = 8;
    for (size_t start = 0; start < set.samples.size(); start += kChunk) {
      std::vector<cv::Mat> images;
      const size_t end = std::min(set.samples.size(), start + kChunk);
      for (size_t i = start; i < end; ++i) images.push_back(set.samples[i].input);
      const torch::Tensor logits = network.forward(LineBatch(images, true));
      for (size_t i = start; i < end; ++i) {
        std::vector<Line> predicted;
        for (const ScoredLine& l : LinesFromHoughMap(ProbabilityMap(logits, static_cast<int>(i - start)), grid, decode,
                                                     config.input))
          predicted.push_back(l.line);
        counts.Merge(CountLineMatches(predicted, set.samples[i].lines, config.input));
      }
    }
  }
  network.train();
  return LineMetricsFrom(counts);
}

// The mean of the training targets: the share of parameter space that is a line.
double MeanTarget(const PreparedSet& set) {
  double sum = 0;
  for (const PreparedSample& s : set.samples) sum += cv::mean(s.target)[0];
  return sum / static_cast<double>(set.samples.size());
}

std::string Fingerprint(const LineTrainConfig& c) {
  std::string s = fmt::format("lines|{}|{}x{}|{}x{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", c.backbone, c.numangle, c.numrho,
                              c.input.width, c.input.height, c.line_kind, c.input_kind, c.overlay_method,
                              c.overlay_seg_model, c.iterations, c.batch_size, c.lr, c.flip, c.prior_bias, c.seed);
  for (const std::string& t : c.train) s += "|" + t;
  return s;
}

}  // namespace

TrainSummary TrainLines(const LineTrainConfig& config, const TrainRun& run) {
  config.Validate();
  const DataParallelGroup group(run.parallel);
  const BatchShard shard = group.ShardOf(config.batch_size);
  const bool show_progress = run.show_progress && group.leader();
  torch::manual_seed(config.seed);
  LineModelInfo info;
  info.backbone = config.backbone;
  info.numangle = config.numangle;
  info.numrho = config.numrho;
  info.input = config.input;
  info.line_kind = config.line_kind.empty() ? "semantic" : config.line_kind;  // the data's kind when not set (below)
  info.input_kind = config.input_kind;
  LineModel model = MakeLineModel(info);  // a wrong backbone fails here, before the data is read

  std::unique_ptr<Pipeline> segmenter;
  const InputMaker make_input = MakeInputMaker(config, segmenter);
  // Everything is read first, so that bad data fails before training.
  const PreparedSet train = Prepare(config.train, config, make_input, show_progress);
  const PreparedSet validation =
      config.validation.empty() ? PreparedSet{} : Prepare(config.validation, config, make_input, show_progress);
  if (config.line_kind.empty()) model.info.line_kind = train.line_kind;

  nn::LineNetworkImpl& network = *model.network;
  // A set without a single line leaves the default (the logit would be -inf).
  const double prior = MeanTarget(train);
  if (config.prior_bias && prior > 0 && prior < 1) network.SetOutputPrior(prior);
  nn::ToChannelsLast(network);
  torch::optim::Adam optimizer(network.parameters(), torch::optim::AdamOptions(config.lr));

  TrainingTask task;
  task.title = "train lines";
  task.metric = "val_mean_f";
  task.fingerprint = Fingerprint(config);
  task.stages = {{"train", config.iterations}};
  task.batch_size = config.batch_size;
  task.validate_every = config.validate_every;
  task.checkpoint_every = config.checkpoint_every;
  task.seed = config.seed;
  task.has_validation = !validation.samples.empty();
  task.group = &group;
  task.make_batch = [&](int, int iteration) -> std::any { return MakeBatch(config, train, iteration, shard); };
  task.step = [&](std::any& any_batch, int, int) {
    const Batch& batch = std::any_cast<Batch&>(any_batch);
    optimizer.zero_grad();
    // The binary cross-entropy's mean over every bin of the group's batch.
    const torch::Tensor sum = torch::nn::functional::binary_cross_entropy_with_logits(
        network.forward(batch.images), batch.targets,
        torch::nn::functional::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kSum));
    const torch::Tensor loss = group.Loss({{sum, static_cast<double>(batch.targets.numel())}});
    loss.backward();
    group.SumGradients(network.parameters());
    optimizer.step();
    return StepResult{true, group.Sum(loss.item<double>()), config.lr};
  };
  task.validate = [&] { return Evaluate(network, config, validation).mean_f; };
  task.save_model = [&](const std::string& path) { SaveLineModel(model, path); };
  BindTrainingState(task, network, optimizer);
  network.train();
  return RunTrainingLoop(task, config.output_dir, run);
}

}  // namespace agronav
